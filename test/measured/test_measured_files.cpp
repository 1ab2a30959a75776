// Measurement files, the measured model's file, gf_estimate, gf_info, gf_compress and
// loading the result in Simulation.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>

#include "../core/tool_run.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/mesh/off_file.h"
#include "deformable_gf/simulation/simulation.h"
#include "measured_fixture.h"

namespace deformable_gf::test {
namespace {

std::string temp_dir() {
  char tmpl[] = "/tmp/dgf_measured_XXXXXX";
  const char* d = mkdtemp(tmpl);
  if (!d) throw std::runtime_error("mkdtemp failed");
  return d;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

// The message read_probe_measurements gives for `text` (empty: none).
std::string read_error(const std::string& text, int num_vertices = 10) {
  const std::string path = temp_dir() + "/m.csv";
  write_text(path, text);
  try {
    read_probe_measurements(path, num_vertices);
  } catch (const ProbeFileError& e) {
    return e.what();
  }
  return "";
}

const char* kHeader = "format,deformable_gf probe measurements,1\n";

TEST(ProbeMeasurementFile, RoundTripKeepsEveryValue) {
  const auto truth = truth_model(2);
  SessionOptions s;
  s.displacement_noise_m = 1e-6;
  s.occluded = 0.2;
  ProbeMeasurements m = probe_session(*truth, s);
  m.presses.resize(7);
  ProbePress pts;
  pts.id = 99;
  pts.vertex = 3;
  pts.force_n = Eigen::Vector3d(0.1, -0.2, 1.0 / 3.0);
  pts.points_m = Eigen::Matrix3Xd::Random(3, 5);
  pts.has_tip = true;
  pts.tip_m = Eigen::Vector3d(1.0 / 7.0, -2e-3, 0.25);
  m.presses.push_back(pts);
  m.presses[1].has_tip = true;
  m.presses[1].tip_m = Eigen::Vector3d(-1.0 / 3.0, 1e-9, 0);
  const std::string path = temp_dir() + "/m.csv";
  write_probe_measurements(m, path);
  const ProbeMeasurements r = read_probe_measurements(path, truth->num_vertices());
  ASSERT_EQ(r.presses.size(), m.presses.size());
  for (size_t p = 0; p < m.presses.size(); ++p) {
    EXPECT_EQ(r.presses[p].id, m.presses[p].id);
    EXPECT_EQ(r.presses[p].vertex, m.presses[p].vertex);
    EXPECT_EQ(r.presses[p].force_n, m.presses[p].force_n);
    ASSERT_EQ(r.presses[p].displacements.size(), m.presses[p].displacements.size());
    for (size_t d = 0; d < m.presses[p].displacements.size(); ++d) {
      EXPECT_EQ(r.presses[p].displacements[d].vertex, m.presses[p].displacements[d].vertex);
      EXPECT_EQ(r.presses[p].displacements[d].u_m, m.presses[p].displacements[d].u_m);
    }
    EXPECT_EQ(r.presses[p].points_m, m.presses[p].points_m);
    EXPECT_EQ(r.presses[p].has_tip, m.presses[p].has_tip);
    if (m.presses[p].has_tip) {
      EXPECT_EQ(r.presses[p].tip_m, m.presses[p].tip_m);
    }
  }
}

TEST(ProbeMeasurementFile, AcceptsCommentsSpacesAndTheDocumentedExample) {
  const std::string text = std::string("# session\n\n") + kHeader +
                           "press,0,2,0,0,-1.5\ntip,0,0.01,0,-0.001\n disp , 0 , 3 , 0.0001 , 0 , -0.0008 \r\n# next\npress,1,2,0.1,0,-1.4\n";
  EXPECT_EQ(read_error(text), "");
}

TEST(ProbeMeasurementFile, MalformedInputNamesTheLineAndTheProblem) {
  const std::string h = kHeader;
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {"", "empty file"},
      {"press,0,1,0,0,1\n", ":1: the first record must be 'format,deformable_gf probe measurements,1'"},
      {"format,deformable_gf probe measurements,2\n", ":1: format version '2' is not supported"},
      {h, "no 'press' record"},
      {h + "press,0,1,0,0\n", ":2: 'press' record has 5 fields, expected 6"},
      {h + "press,0,1,0,0,x\n", ":2: force 'x' is not a number"},
      {h + "press,0,1,0,0,nan\n", ":2: force 'nan' is not a finite number"},
      {h + "press,0,1.5,0,0,1\n", ":2: vertex '1.5' is not a non-negative integer"},
      {h + "press,0,10,0,0,1\n", ":2: vertex 10 is not in the rest mesh (10 vertices)"},
      {h + "press,0,1,0,0,0\n", ":2: press 0 has a zero force"},
      {h + "press,0,1,0,0,1\n#\npress,0,2,0,0,1\n", ":4: press id 0 is already used on line 2"},
      {h + "disp,0,1,0,0,1\n", ":2: press 0 is not declared on an earlier line"},
      {h + "press,0,1,0,0,1\ndisp,0,3,0,0,1\npoint,0,1,2,3\n", ":4: press 0 mixes 'disp' and 'point' records"},
      {h + "press,0,1,0,0,1\ndisp,0,3,0,0,1\ndisp,0,3,0,0,2\n", ":4: vertex 3 is observed twice in press 0"},
      {h + "press,0,1,0,0,1\nforce,0,1,2,3\n", ":3: unknown record 'force'"},
      {h + "press,0,1,0,0,1\ntip,0,1,2\n", ":3: 'tip' record has 4 fields, expected 5"},
      {h + "tip,0,1,2,3\n", ":2: press 0 is not declared on an earlier line"},
      {h + "press,0,1,0,0,1\ntip,0,1,2,3\ntip,0,1,2,3\n", ":4: a second 'tip' record for press 0"},
      {h + "press,0,1,0,0,1\ntip,0,1,inf,3\n", ":3: tip 'inf' is not a finite number"},
      {h + h, ":2: a second 'format' record"},
  };
  for (const Case& c : cases) {
    const std::string e = read_error(c.text);
    EXPECT_NE(e.find(c.expect), std::string::npos) << "input:\n" << c.text << "message: " << e;
  }
}

TEST(MeasuredModelFile, KeepsUncertaintyAndOriginAndOlderFilesStillLoad) {
  const auto truth = truth_model(2);
  SessionOptions s;
  s.repeats = 2;
  s.displacement_noise_m = 0.01 * peak_displacement(*truth, 1.0);
  s.pressed = {truth->free.begin(), truth->free.begin() + 10};
  const GFModel est = estimate_measured_model(rest_mesh(*truth), probe_session(*truth, s), estimate_options(*truth));
  ASSERT_EQ(est.column_uncertainty.size(), 3 * static_cast<Eigen::Index>(est.column_origin.size()));
  EXPECT_TRUE((est.column_uncertainty.array() > 0).all());  // redundant presses: known
  const std::string dir = temp_dir();
  save_model(est, dir + "/est.h5");
  const GFModel back = load_model(dir + "/est.h5");
  EXPECT_EQ(back.provenance.method, "measured");
  EXPECT_FALSE(back.reciprocal());
  EXPECT_EQ(back.column_origin, est.column_origin);
  EXPECT_EQ(back.column_uncertainty, est.column_uncertainty);
  EXPECT_EQ(back.columns, est.columns);
  EXPECT_EQ(back.xi_pp.to_double(), est.xi_pp.to_double());
  // a computed model has none, and its file still loads
  save_model(*truth, dir + "/fem.h5");
  const GFModel fem = load_model(dir + "/fem.h5");
  EXPECT_FALSE(fem.measured());
  EXPECT_TRUE(fem.reciprocal());
  // a measured file with its uncertainty but not the origins (or the reverse) is refused
  {
    const hid_t f = H5Fopen((dir + "/est.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    ASSERT_GE(H5Ldelete(f, "/gf/column_uncertainty", H5P_DEFAULT), 0);
    H5Fclose(f);
  }
  try {
    load_model(dir + "/est.h5");
    ADD_FAILURE() << "a measured model with origins but no uncertainties loaded";
  } catch (const ModelFileError& e) {
    EXPECT_NE(std::string(e.what()).find("has only one of /gf/column_origin and /gf/column_uncertainty"),
              std::string::npos)
        << e.what();
  }
  // neither (a measured model made by other means): loads, without column information
  {
    const hid_t f = H5Fopen((dir + "/est.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    ASSERT_GE(H5Ldelete(f, "/gf/column_origin", H5P_DEFAULT), 0);
    H5Fclose(f);
  }
  const GFModel bare = load_model(dir + "/est.h5");
  EXPECT_EQ(bare.provenance.method, "measured");
  EXPECT_FALSE(bare.measured());
  EXPECT_FALSE(bare.reciprocal());
}

// The whole path on disk: measurements + rest mesh -> gf_estimate -> gf_info,
// gf_compress, Simulation.
struct ToolCase {
  std::shared_ptr<const GFModel> truth = truth_model(2);
  std::string dir = temp_dir();
  std::string csv = dir + "/session.csv", off = dir + "/rest.off", out = dir + "/measured.h5";
  ToolCase() {
    SessionOptions s;
    s.repeats = 2;
    s.displacement_noise_m = 1e-3 * peak_displacement(*truth, 1.0);
    write_probe_measurements(probe_session(*truth, s), csv);
    write_off(off, rest_mesh(*truth));
    std::ofstream fixed(dir + "/fixed.txt");
    for (int v : truth->fixed) fixed << v << "\n";
  }
  std::string estimate(const std::string& extra = "") const {
    return std::string(DGF_GF_ESTIMATE) + " --measurements " + csv + " --mesh " + off +
           " --shear-modulus 1e4 --fix-vertices " + dir + "/fixed.txt --output " + out + " " + extra;
  }
};

TEST(GfEstimate, WritesAModelThatGfInfoGfCompressAndSimulationRead) {
  const ToolCase c;
  const ToolRun r = run(c.estimate("--precision float64 --report " + c.dir + "/report.csv"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("measured model"), std::string::npos) << r.output;
  const GFModel m = load_model(c.out);
  EXPECT_EQ(m.provenance.method, "measured");
  EXPECT_EQ(m.fixed, c.truth->fixed);
  EXPECT_LT(column_error(m, *c.truth, c.truth->free).rms, 0.01 * column_error(m, *c.truth, c.truth->free).truth_rms);
  std::ifstream rep(c.dir + "/report.csv");
  int lines = 0;
  for (std::string l; std::getline(rep, l);) ++lines;
  EXPECT_EQ(lines, 1 + static_cast<int>(c.truth->free.size()));

  const ToolRun info = run(std::string(DGF_GF_INFO) + " " + c.out);
  EXPECT_EQ(info.status, 0) << info.output;
  EXPECT_NE(info.output.find("method          measured"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("not reciprocal (LU path)"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("uncertainty     per GF column"), std::string::npos) << info.output;

  // wavelet compression (6.2.4) of the measured model
  const ToolRun comp = run(std::string(DGF_GF_COMPRESS) + " --epsilon 0.01 " + c.out + " " + c.dir + "/compressed.h5");
  ASSERT_EQ(comp.status, 0) << comp.output;
  const GFModel w = load_model(c.dir + "/compressed.h5");
  EXPECT_TRUE(w.wavelet);
  EXPECT_EQ(w.provenance.method, "measured");
  EXPECT_EQ(w.column_uncertainty, m.column_uncertainty);

  // the node's core: a measured model passes the health check at load (nearly
  // noise-free here) and presses like the truth
  for (const std::string& path : {c.out, c.dir + "/compressed.h5"}) {
    SimulationConfig cfg;
    cfg.shear_modulus = kShearModulus;
    SimulationTool t;
    t.name = "ball";
    t.parts.push_back(ToolPart{RigidTool::sphere(0.01), Eigen::Isometry3d::Identity(), "ball"});
    cfg.tools.push_back(t);
    auto force = [&](std::shared_ptr<const GFModel> model, const std::string& file) {
      Simulation sim(cfg);
      if (file.empty()) sim.load_model(model);
      else sim.load_model(file);
      Eigen::Index top;
      sim.model().mesh.vertices.row(2).maxCoeff(&top);
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = sim.model().length_scale_m * sim.model().mesh.vertices.col(top) + Eigen::Vector3d(0, 0, 0.01 - 0.002);
      sim.set_tool_pose(0, T, 0.0);
      EXPECT_TRUE(sim.step(0.0).solved);
      return sim.solution().force;
    };
    const Eigen::Vector3d f_meas = force(nullptr, path), f_true = force(c.truth, "");
    EXPECT_GT(f_true.norm(), 0);
    EXPECT_LT((f_meas - f_true).norm(), 0.02 * f_true.norm()) << path << ": " << f_meas.transpose() << " vs "
                                                               << f_true.transpose();
  }
}

TEST(GfEstimate, TakesTheRestSurfaceFromAModelFile) {
  const ToolCase c;
  save_model(*c.truth, c.dir + "/truth.h5");
  ToolRun r = run(std::string(DGF_GF_ESTIMATE) + " --measurements " + c.csv + " --model " + c.dir +
                  "/truth.h5 --shear-modulus 1e4 --fix-vertices " + c.dir + "/fixed.txt --precision float64 --output " +
                  c.dir + "/from_model.h5");
  ASSERT_EQ(r.status, 0) << r.output;
  r = run(c.estimate("--precision float64"));
  ASSERT_EQ(r.status, 0) << r.output;
  const GFModel a = load_model(c.dir + "/from_model.h5"), b = load_model(c.out);
  EXPECT_EQ(a.provenance.mesh_hash, b.provenance.mesh_hash);
  EXPECT_LT((a.xi_pp.to_double() - b.xi_pp.to_double()).cwiseAbs().maxCoeff(),
            1e-12 * b.xi_pp.to_double().cwiseAbs().maxCoeff());
}

TEST(GfEstimate, RefusesMalformedInputNamingTheFileAndLine) {
  const ToolCase c;
  write_text(c.dir + "/bad.csv", std::string(kHeader) + "press,0,1,0,0,-1\ndisp,0,2,0,0\n");
  ToolRun r = run(std::string(DGF_GF_ESTIMATE) + " --measurements " + c.dir + "/bad.csv --mesh " + c.off +
                  " --shear-modulus 1e4 --fix-vertices " + c.dir + "/fixed.txt --output " + c.out);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find(c.dir + "/bad.csv:3: 'disp' record has 5 fields, expected 6"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(c.out));
  // a press in the support
  write_text(c.dir + "/fixedpress.csv", std::string(kHeader) + "press,0," + std::to_string(c.truth->fixed[0]) +
                                            ",0,0,-1\ndisp,0,2,0,0,0\n");
  r = run(std::string(DGF_GF_ESTIMATE) + " --measurements " + c.dir + "/fixedpress.csv --mesh " + c.off +
          " --shear-modulus 1e4 --fix-vertices " + c.dir + "/fixed.txt --output " + c.out);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("press 0 (line 2) is at vertex " + std::to_string(c.truth->fixed[0]) +
                          ", which is in the fixed region"),
            std::string::npos)
      << r.output;
  // a press whose points are all far from the object
  write_text(c.dir + "/far.csv", std::string(kHeader) + "press,0,2,0,0,-1\npress,1,3,0,0,-1\npoint,1,5,5,5\n");
  r = run(std::string(DGF_GF_ESTIMATE) + " --measurements " + c.dir + "/far.csv --mesh " + c.off +
          " --shear-modulus 1e4 --fix-vertices " + c.dir + "/fixed.txt --output " + c.out);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("press 0 (line 2) observes no vertex"), std::string::npos) << r.output;
  // options: missing shear modulus, two supports, a missing output folder
  r = run(std::string(DGF_GF_ESTIMATE) + " --measurements " + c.csv + " --mesh " + c.off + " --fix-bottom 0.1 --output " + c.out);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("--shear-modulus is required"), std::string::npos) << r.output;
  r = run(c.estimate("--detect-fixed 1e-6"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("give exactly one of --fix-vertices, --fix-bottom and --detect-fixed"), std::string::npos)
      << r.output;
  r = run(std::string(DGF_GF_ESTIMATE) + " --measurements " + c.csv + " --mesh " + c.off +
          " --shear-modulus 1e4 --fix-bottom 0.1 --output " + c.dir + "/no/such/m.h5");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("does not exist"), std::string::npos) << r.output;
  // the output may not be an input
  r = run(std::string(DGF_GF_ESTIMATE) + " --measurements " + c.csv + " --mesh " + c.off +
          " --shear-modulus 1e4 --fix-bottom 0.1 --output " + c.csv);
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(std::filesystem::exists(c.csv));
}

}  // namespace
}  // namespace deformable_gf::test
