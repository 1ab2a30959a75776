// A wavelet-compressed model file in Simulation: kept compressed (fast summation, thesis
// 3.3.4) it gives the forces of the same file decompressed into dense blocks, to round-off,
// as a sphere presses and slides; no dense GF block is held.
#include <gtest/gtest.h>

#include <filesystem>

#include "deformable_gf/multires/definite_compression.h"
#include "deformable_gf/multires/fast_summation_solver.h"
#include "deformable_gf/multires/wavelet_gf.h"
#include "../core/compliance_checks.h"
#include "sim_fixture.h"

using namespace deformable_gf;

namespace {

std::string compressed_file() {
  static const std::string path = [] {
    const GFModel& m = *test::default_model();
    const SubdivisionHierarchy h = model_hierarchy(m);
    CompressOptions o;
    o.epsilon = 0.05;
    const std::string p = "/tmp/dgf_sim_wavelet_" + std::to_string(::getpid()) + ".h5";
    const auto w = compress_gf(m, h, o);
    keep_compression_definite(m, h, *w);  // as gf_compress does by default
    save_model(with_wavelet_gf(m, h, w, GFPrecision::Float32), p);
    return p;
  }();
  return path;
}

}  // namespace

TEST(SimulationWavelet, CompressedModelGivesTheForcesOfItsDecompressedBlocks) {
  SimulationConfig keep = test::sphere_config(), dense = test::sphere_config();
  keep.decompress_wavelet = false;
  dense.decompress_wavelet = true;
  Simulation a(keep), b(dense);
  a.load_model(compressed_file());
  b.load_model(compressed_file());
  EXPECT_EQ(a.model().xi_pp.cols(), 0);  // nothing dense is held
  EXPECT_GT(b.model().xi_pp.cols(), 0);
  ASSERT_NE(dynamic_cast<const FastSummationSolver*>(&a.solver()), nullptr);
  int in_contact = 0;
  for (int k = 0; k < 12; ++k) {  // press, then slide sideways
    const double depth = k < 6 ? 0.0005 * (k + 1) : 0.003;
    const double dx = k < 6 ? 0.0007 : 0.0007 + 0.0008 * (k - 5);
    const double t = 0.01 * k;
    a.set_tool_pose(0, test::pressed(a.model(), depth, dx), t);
    b.set_tool_pose(0, test::pressed(b.model(), depth, dx), t);
    ASSERT_TRUE(a.step(t).solved);
    ASSERT_TRUE(b.step(t).solved);
    const Eigen::Vector3d fa = a.tool_force()[0], fb = b.tool_force()[0];
    EXPECT_LT((fa - fb).norm(), 1e-7 * fb.norm() + 1e-12) << "step " << k;
    in_contact += fb.norm() > 0;
    EXPECT_GT(fb.z(), 0) << "the object pushes the tool up, step " << k;
  }
  EXPECT_EQ(in_contact, 12);
  // the displayed surface agrees too
  EXPECT_LT((a.deformation() - b.deformation()).cwiseAbs().maxCoeff(), 1e-7 * b.deformation().cwiseAbs().maxCoeff());
  std::filesystem::remove(compressed_file());
}

namespace {

// A compression that thresholding left indefinite, as gf_compress --allow-indefinite writes
// it: the default model brought near singular (made_ill_conditioned), then thresholded at
// eps 0.1.
struct IndefiniteFiles {
  std::string dense, compressed;
  double compressed_min = 0;  // smallest eigenvalue of the compression's sym(Xi D_a^-1)
};

const IndefiniteFiles& indefinite_files() {
  static const IndefiniteFiles f = [] {
    GFModel m = test::made_ill_conditioned(*test::default_model());
    const SubdivisionHierarchy h = model_hierarchy(m);
    m.xi_up = GFMatrix(m.xi_up.to_double(), GFPrecision::Float64);  // a file holds one precision
    CompressOptions o;
    o.epsilon = 0.1;
    auto w = compress_gf(m, h, o);
    IndefiniteFiles out;
    const GFModel thresholded = with_wavelet_gf(m, h, w, GFPrecision::Float64);
    out.compressed_min = test::sym_eigenvalues(test::compliance_of(thresholded.xi_pp.to_double(), m))(0);
    const std::string stem = "/tmp/dgf_sim_indefinite_" + std::to_string(::getpid());
    out.dense = stem + "_dense.h5";
    out.compressed = stem + "_w.h5";
    save_model(m, out.dense);
    save_model(with_wavelet_gf(m, h, w, GFPrecision::Float32), out.compressed);
    return out;
  }();
  return f;
}

}  // namespace

// The node's default ~indefinite_model (refuse) keeps the model it had; symmetrize renders
// the compression from its symmetric part: a press pushes the ball out, more with depth,
// near the definite model it was compressed from, and every accepted contact set does
// positive work (its capacitance was certified by Cholesky).
TEST(SimulationWavelet, AnIndefiniteCompressionIsRefusedOrRenderedFromItsSymmetricPart) {
  const IndefiniteFiles& f = indefinite_files();
  ASSERT_LT(f.compressed_min, 0) << "the case must be indefinite after thresholding";
  SimulationConfig refuse = test::sphere_config();
  refuse.decompress_wavelet = false;
  Simulation kept(refuse);
  kept.load_model(test::default_model());
  try {
    kept.load_model(f.compressed);
    ADD_FAILURE() << "an indefinite compression was loaded under ~indefinite_model refuse";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("indefinite"), std::string::npos) << e.what();
  }
  EXPECT_EQ(kept.model().xi_pp.cols(), test::default_model()->xi_pp.cols()) << "the previous model stays";

  SimulationConfig sym = refuse;
  sym.indefinite_model = IndefinitePolicy::Symmetrize;
  Simulation a(sym), b(test::sphere_config());
  const std::string warning = a.load_model(f.compressed);
  EXPECT_NE(warning.find("symmetric part"), std::string::npos) << warning;
  b.load_model(f.dense);
  ASSERT_NE(dynamic_cast<const FastSummationSolver*>(&a.solver()), nullptr);
  EXPECT_TRUE(a.solver().symmetric_path());
  double last = 0;
  int solved = 0;
  for (int k = 0; k < 8; ++k) {
    const double depth = 0.0004 * (k + 1), t = 0.01 * k;
    a.set_tool_pose(0, test::pressed(a.model(), depth), t);
    b.set_tool_pose(0, test::pressed(b.model(), depth), t);
    ASSERT_TRUE(b.step(t).solved);
    StepResult r;
    try {
      r = a.step(t);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "step " << k << ": " << e.what();
      continue;
    }
    ASSERT_TRUE(r.solved);
    ++solved;
    const Eigen::Vector3d fa = a.tool_force()[0], fb = b.tool_force()[0];
    EXPECT_GT(fa.z(), last) << "pushes up, more with depth: step " << k;
    last = fa.z();
    EXPECT_LT((fa - fb).norm(), 0.25 * fb.norm()) << "step " << k << ": " << fa.transpose() << " vs " << fb.transpose();
    const ContactSolution& s = a.solution();
    Eigen::Matrix3Xd u = a.deformation()(Eigen::all, s.constrained);
    EXPECT_GT((u.array() * s.nodal_forces.array()).sum(), 0) << "positive work, step " << k;
  }
  EXPECT_EQ(solved, 8);
  std::filesystem::remove(f.dense);
  std::filesystem::remove(f.compressed);
}
