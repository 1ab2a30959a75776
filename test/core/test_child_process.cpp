// run_in_child: results, exceptions and crashes of the child come back to the parent,
// and the child does not outlive a killed parent.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <fstream>
#include <string>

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

namespace {
// 'Z' (zombie), or gone: the process has ended.
bool ended(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  if (!stat) return true;
  std::string line;
  std::getline(stat, line);
  const size_t close = line.rfind(')');
  return close != std::string::npos && close + 2 < line.size() && line[close + 2] == 'Z';
}
}  // namespace

TEST(ChildProcess, TheChildDiesWithAKilledParent) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t parent = fork();
  ASSERT_GE(parent, 0);
  if (parent == 0) {  // a gf_precompute stand-in whose child works for a long time
    close(fds[0]);
    try {
      run_in_child([&] {
        const pid_t me = getpid();
        if (write(fds[1], &me, sizeof me) != sizeof me) _exit(5);
        sleep(60);
        return std::vector<char>{};
      });
    } catch (...) {
    }
    _exit(0);
  }
  close(fds[1]);
  pid_t child = 0;
  ASSERT_EQ(read(fds[0], &child, sizeof child), static_cast<ssize_t>(sizeof child));
  close(fds[0]);
  ASSERT_FALSE(ended(child));
  kill(parent, SIGKILL);  // as kill -9 of the tool
  waitpid(parent, nullptr, 0);
  bool gone = false;
  for (int i = 0; i < 200 && !gone; ++i) {
    gone = ended(child);
    if (!gone) usleep(10000);
  }
  EXPECT_TRUE(gone) << "the child " << child << " outlived its killed parent";
  if (!gone) kill(child, SIGKILL);
}
