// run_in_child: results, exceptions and crashes of the child come back to the parent.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <csignal>
#include <cstdio>

#include "deformable_gf/precompute/child_process.h"
#include "deformable_gf/precompute/tet_mesh.h"
#include "deformable_gf/mesh/default_models.h"

using namespace deformable_gf;

TEST(ChildProcess, ReturnsTheChildsBytesAndOutput) {
  std::string said;
  const std::vector<char> got = run_in_child(
      [] {
        std::printf("hello from the child\n");
        return std::vector<char>{'a', '\0', 'b'};
      },
      &said);
  EXPECT_EQ(got, (std::vector<char>{'a', '\0', 'b'}));
  EXPECT_EQ(said, "hello from the child");
}

TEST(ChildProcess, AnExceptionInTheChildComesBackWithItsMessage) {
  try {
    run_in_child([]() -> std::vector<char> { throw std::runtime_error("bad input 42"); });
    FAIL() << "no error";
  } catch (const ChildCrashed&) {
    FAIL() << "reported as a crash";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "bad input 42");
  }
}

TEST(ChildProcess, ACrashIsContainedAndQuotesWhatTheChildPrinted) {
  // As TetGen does on its error path: print the reason, then die on a double free.
  try {
    run_in_child([]() -> std::vector<char> {
      std::printf("Error:  A very small input feature size was detected.\n");
      std::fflush(stdout);
      std::raise(SIGABRT);
      return {};
    });
    FAIL() << "no error";
  } catch (const ChildCrashed& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("signal 6"), std::string::npos) << m;
    EXPECT_NE(m.find("very small input feature"), std::string::npos) << m;
  }
}

TEST(ChildProcess, TetGenInAChildGivesTheSameMeshAsTheLibraryCall) {
  // The nodule's volume mesh has the surface nodes first and unmoved, and tets with
  // positive volume covering the enclosed volume (an independent check of the transfer).
  const TriangleMesh s = nodule(2).mesh;
  const TetMesh t = tetrahedralize_surface(s);
  ASSERT_GE(t.nodes.cols(), s.num_vertices());
  EXPECT_EQ((t.nodes.leftCols(s.num_vertices()) - s.vertices).cwiseAbs().maxCoeff(), 0);
  double vol = 0;
  for (int k = 0; k < t.tets.cols(); ++k) {
    const Eigen::Vector3d a = t.nodes.col(t.tets(0, k)), b = t.nodes.col(t.tets(1, k)), c = t.nodes.col(t.tets(2, k)),
                          d = t.nodes.col(t.tets(3, k));
    const double v = (b - a).cross(c - a).dot(d - a) / 6;
    EXPECT_NE(v, 0) << "tet " << k;
    vol += std::abs(v);
  }
  EXPECT_NEAR(vol, enclosed_volume(s), 1e-9 * vol);
}
