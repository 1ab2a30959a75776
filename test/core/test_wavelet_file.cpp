// Wavelet-compressed model files (format version 4) and gf_compress / gf_info.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <array>
#include <cstdio>
#include <numeric>
#include <random>

#include "deformable_gf/multires/fast_summation_solver.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/mesh_io.h"
#include "deformable_gf/io/model_file.h"
#include "fixtures.h"
#include "tool_run.h"

namespace deformable_gf {
namespace {

std::string tmp(const std::string& name) { return "/tmp/dgf_wavelet_" + name + ".h5"; }

using test::run;
using test::ToolRun;

int stored_version(const std::string& path, bool* has_dense) {
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  int32_t v = -1;
  hid_t a = H5Aopen(file, "format_version", H5P_DEFAULT);
  H5Aread(a, H5T_NATIVE_INT32, &v);
  H5Aclose(a);
  *has_dense = H5Lexists(file, "/gf/xi_pp", H5P_DEFAULT) > 0;
  H5Fclose(file);
  return v;
}

TEST(WaveletFile, RoundTripKeepsTheSparseBlocksExactly) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const SubdivisionHierarchy h = model_hierarchy(*f.model);  // recovered from the nested ids
  ASSERT_EQ(h.levels(), 3);
  CompressOptions o;
  o.wavelet = {WaveletBasis::Butterfly, true};
  o.epsilon = 0.05;
  o.threshold_base = true;
  const GFModel c = with_wavelet_gf(*f.model, h, compress_gf(*f.model, h, o));
  save_model(c, tmp("v4"));
  bool dense = true;
  EXPECT_EQ(stored_version(tmp("v4"), &dense), kModelFormatVersion);
  // older readers refuse the file by its version; even one that ignored it finds no dense GF datasets
  EXPECT_FALSE(dense);
  const GFModel r = load_model(tmp("v4"));
  ASSERT_TRUE(r.wavelet);
  EXPECT_EQ(r.provenance.format_version, kModelFormatVersion);
  EXPECT_EQ(r.wavelet->pp.col_ptr, c.wavelet->pp.col_ptr);
  EXPECT_EQ(r.wavelet->pp.row, c.wavelet->pp.row);
  EXPECT_EQ(r.wavelet->pp.blocks, c.wavelet->pp.blocks);
  EXPECT_EQ(r.wavelet->up.blocks, c.wavelet->up.blocks);
  EXPECT_EQ(r.wavelet->domains_pp, c.wavelet->domains_pp);
  EXPECT_EQ(r.wavelet->options.wavelet.basis, WaveletBasis::Butterfly);
  EXPECT_TRUE(r.wavelet->options.threshold_base);
  EXPECT_EQ(r.wavelet->options.epsilon, 0.05);
  // loaded models are decompressed into the file's storage precision (float32 here), chunk
  // by chunk: the same numbers as a whole decompression rounded to float
  EXPECT_EQ(r.xi_pp.precision(), GFPrecision::Float32);
  EXPECT_EQ(r.xi_pp.to_double(), c.xi_pp.to_double().cast<float>().cast<double>());
  EXPECT_EQ(r.xi_up.to_double(), c.xi_up.to_double().cast<float>().cast<double>());
  EXPECT_FALSE(r.reciprocal());
  // a dense model: the same version, with its dense GF datasets
  save_model(*f.model, tmp("v3"));
  EXPECT_EQ(stored_version(tmp("v3"), &dense), kModelFormatVersion);
  EXPECT_TRUE(dense);
  // a corrupted block is caught by its checksum
  {
    hid_t file = H5Fopen(tmp("v4").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    hid_t d = H5Dopen2(file, "/wavelet/pp_blocks", H5P_DEFAULT);
    std::vector<float> b(c.wavelet->pp.blocks);
    b[5] += 1.0f;
    H5Dwrite(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, b.data());
    H5Dclose(d);
    H5Fclose(file);
  }
  try {
    load_model(tmp("v4"));
    ADD_FAILURE() << "corrupted file accepted";
  } catch (const ModelFileError& e) {
    EXPECT_NE(std::string(e.what()).find("checksum mismatch in dataset '/wavelet/pp_blocks'"), std::string::npos)
        << e.what();
  }
  std::remove(tmp("v4").c_str());
  std::remove(tmp("v3").c_str());
}

TEST(WaveletFile, CompressAndInfoTools) {
  const std::string dense = tmp("tool_dense"), out = tmp("tool_c");
  ToolRun r = run(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 2 --quiet --output " + dense);
  ASSERT_EQ(r.status, 0) << r.output;
  r = run(std::string(DGF_GF_COMPRESS) + " --epsilon 0.05 --basis linear " + dense + " " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("lifted linear wavelets, eps 0.05"), std::string::npos) << r.output;
  r = run(std::string(DGF_GF_INFO) + " " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("format version " + std::to_string(kModelFormatVersion)), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("wavelet GFs     lifted linear, eps 0.05 (base level kept), 2 levels"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("compression "), std::string::npos) << r.output;
  r = run(std::string(DGF_GF_COMPRESS) + " --epsilon 0.1 --basis butterfly --unlifted --threshold-base " + dense + " " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  const GFModel m = load_model(out);
  ASSERT_TRUE(m.wavelet);
  EXPECT_FALSE(m.wavelet->options.wavelet.lifted);
  EXPECT_TRUE(m.wavelet->options.threshold_base);
  // the fast-summation CMA runs on the file and agrees with the dense CMA on its decompressed
  // GFs, which a loaded model holds in float32: agreement to float rounding times cond(C)
  auto mp = std::make_shared<GFModel>(m);
  FastSummationSolver fast(mp, model_hierarchy(m), 1e4);
  CapacitanceSolver ref(mp, 1e4);
  const std::vector<int> S = test::top_vertices(m, 5);
  fast.set_constraints(S);
  ref.set_constraints(S);
  const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, 5, -5e-4);
  EXPECT_LT((fast.solve(u).force - ref.solve(u).force).norm(), 3e-5 * ref.solve(u).force.norm());

  // bad input
  for (const char* eps : {"0", "1", "1.5", "-0.2"}) {
    r = run(std::string(DGF_GF_COMPRESS) + " --epsilon " + eps + " --basis linear " + dense + " " + out);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.output.find("--epsilon must be in (0, 1)"), std::string::npos) << r.output;
  }
  r = run(std::string(DGF_GF_COMPRESS) + " --epsilon 0.1 --basis haar " + dense + " " + out);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("unknown wavelet basis 'haar'"), std::string::npos) << r.output;
  r = run(std::string(DGF_GF_COMPRESS) + " --epsilon 0.1 " + out + " " + tmp("again"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("already wavelet-compressed"), std::string::npos) << r.output;
  // a mesh without subdivision connectivity: the level-1 nodule with shuffled vertex ids
  TriangleMesh mesh = nodule(1).mesh;
  std::vector<int> perm(mesh.num_vertices());
  std::iota(perm.begin(), perm.end(), 0);
  std::mt19937 rng(5);
  std::shuffle(perm.begin(), perm.end(), rng);
  TriangleMesh shuffled = mesh;
  for (int v = 0; v < mesh.num_vertices(); ++v) shuffled.vertices.col(perm[v]) = mesh.vertices.col(v);
  for (int fi = 0; fi < mesh.num_faces(); ++fi)
    for (int k = 0; k < 3; ++k) shuffled.faces(k, fi) = perm[mesh.faces(k, fi)];
  write_mesh("/tmp/dgf_wavelet_shuffled.ply", shuffled);
  r = run(std::string(DGF_GF_PRECOMPUTE) + " --mesh /tmp/dgf_wavelet_shuffled.ply --fix-bottom 0.2 --quiet --output " +
          tmp("shuffled"));
  ASSERT_EQ(r.status, 0) << r.output;
  r = run(std::string(DGF_GF_COMPRESS) + " --epsilon 0.1 " + tmp("shuffled") + " " + out);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("use gf_remesh first"), std::string::npos) << r.output;
  for (const std::string& p : {dense, out, tmp("shuffled")}) std::remove(p.c_str());
}

}  // namespace
}  // namespace deformable_gf

namespace deformable_gf {
namespace {

TEST(WaveletBench, QuickRunReportsEveryCombination) {
  const test::ToolRun b = test::run(std::string(DGF_BENCH_WAVELET) + " --quick --csv /tmp/dgf_wavelet_bench.csv");
  ASSERT_EQ(b.status, 0) << b.output;
  int rows = 0;
  for (size_t at = 0; (at = b.output.find("| nodule L3 |", at)) != std::string::npos; ++at) {
    const std::string line = b.output.substr(at, b.output.find('\n', at) - at);
    std::vector<std::string> cells;
    for (size_t a = 1, e; (e = line.find('|', a)) != std::string::npos; a = e + 1) cells.push_back(line.substr(a, e - a));
    ASSERT_GE(cells.size(), 12u) << line;
    const double eps = std::stod(cells[3]), ratio = std::stod(cells[4]), rms = std::stod(cells[5]);
    EXPECT_GT(ratio, 1.0) << line;
    EXPECT_LT(rms, 3 * eps) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 12);  // 4 bases x 3 thresholds
  EXPECT_EQ(test::run(std::string(DGF_BENCH_WAVELET) + " --bogus").status, 2);
}

}  // namespace
}  // namespace deformable_gf
