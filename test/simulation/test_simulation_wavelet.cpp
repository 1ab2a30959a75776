// A wavelet-compressed model file in Simulation: kept compressed (fast summation, thesis
// 3.3.4) it gives the forces of the same file decompressed into dense blocks, to round-off,
// as a sphere presses and slides; no dense GF block is held.
#include <gtest/gtest.h>

#include <filesystem>

#include "deformable_gf/multires/fast_summation_solver.h"
#include "deformable_gf/multires/wavelet_gf.h"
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
    save_model(with_wavelet_gf(m, h, compress_gf(m, h, o), GFPrecision::Float32), p);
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
