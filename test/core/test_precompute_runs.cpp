// Precompute runs beyond "all columns in one go": contactable subsets, shards on two
// processes joined by gf_merge, a SIGKILLed run resumed from its checkpoint, and the
// errors for files that do not belong together.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <regex>
#include <variant>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/cma/incremental_deformation.h"
#include "deformable_gf/io/model_checkpoint.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/precompute/bem_precompute.h"
#include "fixtures.h"

extern char** environ;

using namespace deformable_gf;

namespace {

std::string sh(const std::string& cmd, int* status = nullptr) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::array<char, 512> buf;
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int st = WEXITSTATUS(pclose(p));
  if (status) *status = st;
  return out;
}

double max_diff(const GFMatrix& a, const GFMatrix& b) {
  return (a.to_double() - b.to_double()).cwiseAbs().maxCoeff();
}

const std::string kPre = std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 2 --quiet";

}  // namespace

TEST(ContactableSubset, ColumnsMatchTheFullModelAndMissingOnesAreRefused) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float64);
  const GFModel& full = *f.model;
  const std::vector<int> top = test::top_vertices(full, 12);
  FemOptions opt;
  opt.element = ElementOrder::Linear;  // as the fixture's full model
  opt.precision = GFPrecision::Float64;
  opt.columns.vertices = top;
  const TriangleMesh mesh = nodule(2).mesh;
  const GFModel sub = precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, opt);
  EXPECT_EQ(sub.columns.size(), 12u);
  const std::string path = "/tmp/dgf_test_contactable.h5";
  save_model(sub, path);
  const auto loaded = std::make_shared<const GFModel>(load_model(path));
  EXPECT_EQ(loaded->provenance.format_version, kModelFormatVersion);
  EXPECT_EQ(loaded->columns, sub.columns);
  const Eigen::MatrixXd a = loaded->xi_pp.to_double(), b = full.xi_pp.to_double();
  for (int v : top) {
    const Eigen::Index c = 3 * full.free_index()[v];
    EXPECT_LT((a.middleCols<3>(c) - b.middleCols<3>(c)).norm(), 1e-12 * b.norm()) << "vertex " << v;
  }
  // The CMA on the subset model answers as on the full model for S inside it...
  CapacitanceSolver cs(loaded, 1e4), cf(f.model, 1e4);
  const std::vector<int> S(top.begin(), top.begin() + 3);
  cs.set_constraints(S);
  cf.set_constraints(S);
  const Eigen::Matrix3Xd uS = Eigen::Matrix3Xd::Constant(3, 3, -1e-4);
  EXPECT_LT((cs.solve(uS).tractions - cf.solve(uS).tractions).norm(), 1e-9 * cf.solve(uS).tractions.norm());
  // ...and refuses a free vertex without columns, naming it.
  int outside = -1;
  for (int v : full.free)
    if (!loaded->has_column(v)) outside = v;
  test::expect_msg([&] { cs.set_constraints({top[0], outside}); },
                   "vertex " + std::to_string(outside) + " has no GF column");
  EXPECT_EQ(cs.constrained(), S);  // the previous set stays in force
  // Only the computed columns are in memory, in the precompute's result and after loading,
  // and the whole deformation still equals the full model's.
  for (const GFModel* m : {&sub, loaded.get()}) {
    EXPECT_FALSE(m->xi_pp.all_columns_stored());
    EXPECT_EQ(std::visit([](const auto& d) { return d.cols(); }, m->xi_pp.data()), 36);
    EXPECT_EQ(m->xi_pp.cols(), full.xi_pp.cols());
  }
  const Eigen::Matrix3Xd us = cs.displacements(cs.solve(uS)), uf = cf.displacements(cf.solve(uS));
  EXPECT_LT((us - uf).norm(), 1e-9 * uf.norm());
  std::remove(path.c_str());
}

TEST(Sharding, TwoProcessesMergedEqualOneProcess) {
  for (const char* method : {"fem", "bem"}) {
    const std::string m = std::string(" --method ") + method;
    const std::string single = "/tmp/dgf_test_single.h5", s0 = "/tmp/dgf_test_shard0.h5",
                      s1 = "/tmp/dgf_test_shard1.h5", merged = "/tmp/dgf_test_merged.h5";
    for (const auto& p : {single, s0, s1, merged}) std::remove(p.c_str());
    int st = 0;
    sh(kPre + m + " --output " + single, &st);
    ASSERT_EQ(st, 0);
    const GFModel ref = load_model(single);
    const int n = static_cast<int>(ref.free.size()), half = n / 2;
    // both shards at once, as two local processes; BEM through --shard K/N (as under mpirun)
    const bool by_range = std::string(method) == "fem";
    const std::string r0 = by_range ? " --columns 0:" + std::to_string(half) : " --shard 0/2";
    const std::string r1 = by_range ? " --columns " + std::to_string(half) + ":" + std::to_string(n) : " --shard 1/2";
    const std::string out = sh("(" + kPre + m + r0 + " --output " + s0 + " & " + kPre + m + r1 + " --output " + s1 +
                               " & wait)", &st);
    EXPECT_NE(sh(std::string(DGF_GF_INFO) + " " + s0, &st).find("partial model"), std::string::npos);
    EXPECT_EQ(st, 1);
    sh(std::string(DGF_GF_MERGE) + " " + merged + " " + s1 + " " + s0, &st);
    ASSERT_EQ(st, 0) << out;
    const GFModel got = load_model(merged);
    // float32 storage; different block boundaries may change the last bits of a solve
    EXPECT_LE(max_diff(got.xi_pp, ref.xi_pp), 1e-6 * ref.xi_pp.to_double().cwiseAbs().maxCoeff()) << method;
    EXPECT_LE(max_diff(got.xi_up, ref.xi_up), 1e-6 * ref.xi_up.to_double().cwiseAbs().maxCoeff()) << method;
    EXPECT_EQ(got.has_gravity(), ref.has_gravity());
    EXPECT_EQ(got.provenance.mesh_hash, ref.provenance.mesh_hash);
    // what does not belong together is named
    const std::string missing = sh(std::string(DGF_GF_MERGE) + " " + merged + " " + s0, &st);
    EXPECT_EQ(st, 1);
    EXPECT_NE(missing.find("shards do not cover the column list"), std::string::npos) << missing;
    const std::string twice = sh(std::string(DGF_GF_MERGE) + " " + merged + " " + s0 + " " + s0 + " " + s1, &st);
    EXPECT_NE(twice.find("shards overlap"), std::string::npos) << twice;
    for (const auto& p : {single, s0, s1, merged}) std::remove(p.c_str());
  }
}

TEST(Sharding, MismatchedShardsAreNamed) {
  const std::string a = "/tmp/dgf_test_mm_a.h5", b = "/tmp/dgf_test_mm_b.h5", c = "/tmp/dgf_test_mm_c.h5";
  for (const auto& p : {a, b, c}) std::remove(p.c_str());
  sh(kPre + " --columns 0:10 --output " + a);
  sh(kPre + " --poisson 0.3 --columns 10:20 --output " + b);
  int st = 0;
  std::string out = sh(std::string(DGF_GF_MERGE) + " " + c + " " + a + " " + b, &st);
  EXPECT_EQ(st, 1);
  EXPECT_NE(out.find("different material"), std::string::npos) << out;
  std::remove(b.c_str());
  sh(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 2 --fix-bottom 0.3 --quiet --columns 10:20 --output " + b);
  out = sh(std::string(DGF_GF_MERGE) + " " + c + " " + a + " " + b, &st);
  EXPECT_NE(out.find("different mesh hash"), std::string::npos) << out;
  // resuming a partial file with another problem is refused too
  out = sh(kPre + " --poisson 0.3 --columns 0:10 --output " + a, &st);
  EXPECT_EQ(st, 1);
  EXPECT_NE(out.find("partial model of another problem (different material"), std::string::npos) << out;
  // another interior density is another volume mesh: its columns must not be mixed in
  std::remove(b.c_str());
  sh(kPre + " --max-volume 1e-8 --columns 10:20 --output " + b);
  out = sh(std::string(DGF_GF_MERGE) + " " + c + " " + a + " " + b, &st);
  EXPECT_EQ(st, 1);
  EXPECT_NE(out.find("different volume mesh ("), std::string::npos) << out;
  EXPECT_NE(out.find("max volume 1e-08 m^3) vs "), std::string::npos) << out;
  out = sh(kPre + " --max-volume 1e-8 --columns 0:10 --output " + a, &st);
  EXPECT_EQ(st, 1);
  EXPECT_NE(out.find("partial model of another problem (different volume mesh"), std::string::npos) << out;
  out = sh(kPre + " --quality 1.3 --columns 0:10 --output " + a, &st);
  EXPECT_EQ(st, 1);
  EXPECT_NE(out.find("different volume mesh"), std::string::npos) << out;
  for (const auto& p : {a, b, c}) std::remove(p.c_str());
}

// SIGKILL part-way through the column solves, rerun the same command: the rerun says how
// many columns it resumed, computes only the rest, and the result equals an
// uninterrupted run.
TEST(Resume, KilledRunResumesToTheUninterruptedResult) {
  const std::string out = "/tmp/dgf_test_killed.h5", ref_path = "/tmp/dgf_test_unkilled.h5";
  std::remove(out.c_str());
  std::remove(ref_path.c_str());
  const std::vector<std::string> args = {DGF_GF_PRECOMPUTE, "--builtin", "nodule", "--levels", "3", "--method",
                                         "bem", "--block-vertices", "2", "--output", out};
  int err[2];
  ASSERT_EQ(pipe(err), 0);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, err[1], 2);
  posix_spawn_file_actions_addclose(&fa, err[0]);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
  close(err[1]);
  // Read the progress bar until at least 10% of the columns are done, then kill.
  std::string text;
  std::regex done_re(R"((\d+)/(\d+) )");
  char buf[256];
  bool killed = false;
  for (ssize_t k; !killed && (k = read(err[0], buf, sizeof(buf))) > 0;) {
    text.append(buf, k);
    std::smatch m;
    std::string tail = text.substr(text.size() > 200 ? text.size() - 200 : 0);
    for (std::sregex_iterator it(tail.begin(), tail.end(), done_re), end; it != end; ++it)
      if (std::stoi((*it)[1]) * 10 >= std::stoi((*it)[2])) killed = kill(pid, SIGKILL) == 0;
  }
  close(err[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(killed) << text;
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  EXPECT_NE(sh(std::string(DGF_GF_INFO) + " " + out).find("partial model"), std::string::npos);

  std::string cmd;
  for (const auto& a : args) cmd += a + " ";
  int st = 0;
  const std::string rerun = sh(cmd, &st);
  ASSERT_EQ(st, 0) << rerun;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(rerun, m, std::regex(R"(resuming \S+: (\d+) of (\d+) column vertices already done)")))
      << rerun;
  const int resumed = std::stoi(m[1]), total = std::stoi(m[2]);
  EXPECT_GT(resumed, 0);
  EXPECT_LT(resumed, total);
  EXPECT_EQ(resumed % 2, 0) << "whole blocks only";
  // the rerun solved exactly the remaining columns
  ASSERT_TRUE(std::regex_search(rerun, m, std::regex(R"((\d+) solves)")));
  EXPECT_EQ(std::stoi(m[1]), 3 * (total - resumed));

  sh(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 3 --method bem --quiet --output " + ref_path, &st);
  ASSERT_EQ(st, 0);
  const GFModel got = load_model(out), ref = load_model(ref_path);
  EXPECT_LE(max_diff(got.xi_pp, ref.xi_pp), 1e-6 * ref.xi_pp.to_double().cwiseAbs().maxCoeff());
  EXPECT_LE(max_diff(got.xi_up, ref.xi_up), 1e-6 * ref.xi_up.to_double().cwiseAbs().maxCoeff());
  std::remove(out.c_str());
  std::remove(ref_path.c_str());
}

// A moving support: the fixed-vertex columns against a direct FEM solve with the support
// displaced (and one contact held), through the CMA and the model file.
TEST(FixedColumns, MovingSupportMatchesADirectSolve) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float64);
  FemOptions opt;
  opt.element = ElementOrder::Linear;  // the direct solve holds and loads vertices as nodes
  opt.precision = GFPrecision::Float64;
  opt.fixed_columns = true;
  const TriangleMesh mesh = nodule(2).mesh;
  const std::string path = "/tmp/dgf_test_fixed_columns.h5";
  save_model(precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, opt), path);
  const auto m = std::make_shared<const GFModel>(load_model(path));
  ASSERT_TRUE(m->has_fixed_columns());
  const double G = 1e4, L = m->length_scale_m;
  // support tilted and lifted: u = (1e-4 x_y, 0, 2e-4 + 1e-3 x_x) [m] at the fixed vertices
  Eigen::Matrix3Xd ub(3, m->fixed.size());
  for (size_t i = 0; i < m->fixed.size(); ++i) {
    const Eigen::Vector3d x = L * m->mesh.vertices.col(m->fixed[i]);
    ub.col(i) << 1e-4 * x.y() / L, 0, 2e-4 + 1e-3 * x.x();
  }
  const std::vector<int> S = test::top_vertices(*m, 1);
  const Eigen::Matrix3Xd uS = Eigen::Matrix3Xd::Constant(3, 1, -5e-4);
  CapacitanceSolver cma(m, G);
  EXPECT_THROW(cma.set_support_displacement(Eigen::Matrix3Xd::Zero(3, 2)), std::invalid_argument);
  cma.set_support_displacement(ub);
  cma.set_constraints(S);
  const ContactSolution sol = cma.solve(uS);
  const Eigen::Matrix3Xd u = cma.displacements(sol);
  // direct: Dirichlet on fixed (ub) and S (uS), nondimensional, G = 1 then scaled
  std::vector<int> dir = m->fixed;
  dir.push_back(S[0]);
  Eigen::Matrix3Xd vals(3, dir.size());
  vals.leftCols(m->fixed.size()) = ub / L;
  vals.col(m->fixed.size()) = uS / L;
  Eigen::Matrix3Xd reactions;
  const Eigen::Matrix3Xd ud = solve_dirichlet(f.setup.K, dir, vals,
                                              Eigen::Matrix3Xd::Zero(3, f.setup.tets.nodes.cols()), &reactions);
  const Eigen::Matrix3Xd u_direct = ud.leftCols(m->num_vertices()) * L;
  EXPECT_LT((u - u_direct).norm(), 1e-8 * u_direct.norm());
  const Eigen::Vector3d pS = reactions.col(m->fixed.size()) / m->areas(S[0]) * G;
  EXPECT_LT((sol.tractions.col(0) - pS).norm(), 1e-8 * pS.norm());
  const Eigen::Matrix3Xd p_support = cma.support_tractions(sol);
  for (size_t i = 0; i < m->fixed.size(); ++i)
    EXPECT_LT((p_support.col(i) - reactions.col(i) / m->areas(m->fixed[i]) * G).norm(), 1e-8 * pS.norm());
  // incremental summation follows the support in and out
  IncrementalDeformation inc;
  EXPECT_LT((inc.update(cma, sol) - u).norm(), 1e-12 * u.norm());
  // back to the reference support
  cma.set_support_displacement(Eigen::Matrix3Xd::Zero(3, m->fixed.size()));
  const ContactSolution ref = cma.solve(uS);
  EXPECT_EQ(ref.support, nullptr);
  EXPECT_LT((inc.update(cma, ref) - cma.displacements(ref)).norm(), 1e-12 * u.norm());
  std::remove(path.c_str());
}

// Translating the whole support by d moves the body rigidly: every free vertex by d, no
// support traction. Exact for FEM, and for BEM too (H annihilates constants by (B.6)).
TEST(FixedColumns, RigidSupportTranslationMovesTheBodyRigidly) {
  const TriangleMesh mesh = nodule(2).mesh;
  const std::vector<int> fixed = nodule_fixed_vertices(mesh);
  FemOptions fo;
  fo.precision = GFPrecision::Float64;
  fo.fixed_columns = true;
  BemOptions bo;
  bo.precision = GFPrecision::Float64;
  bo.fixed_columns = true;
  const Eigen::Vector3d d(1e-3, -2e-3, 5e-4);
  for (const GFModel& m : {precompute_fem(mesh, fixed, 0.4, fo), precompute_bem(mesh, fixed, 0.4, bo)}) {
    ASSERT_TRUE(m.has_fixed_columns()) << m.provenance.method;
    Eigen::VectorXd ub(3 * m.fixed.size());
    for (size_t i = 0; i < m.fixed.size(); ++i) ub.segment<3>(3 * i) = d;
    const Eigen::VectorXd u = m.xi_pu.to_double() * ub, p = m.xi_uu.to_double() * ub;
    for (size_t i = 0; i < m.free.size(); ++i)
      EXPECT_LT((u.segment<3>(3 * i) - d).norm(), 1e-9 * d.norm()) << m.provenance.method << " vertex " << m.free[i];
    EXPECT_LT(p.cwiseAbs().maxCoeff(), 1e-8 * d.norm()) << m.provenance.method;
  }
}

// A full disk (emulated by a file-size limit with SIGXFSZ ignored, so writes fail with
// EFBIG) while the checkpoint reserves its space: a clear error, exit status 1, no
// broken file left, and the same command succeeds once there is room.
TEST(Resume, FullDiskWhileReservingFailsCleanly) {
  const std::string out = "/tmp/dgf_test_diskfull.h5";
  std::remove(out.c_str());
  const std::string cmd = kPre + " --method bem --output " + out;
  int st = 0;
  const std::string msg = sh("bash -c \"trap '' XFSZ; ulimit -f 64; " + cmd + "\"", &st);
  EXPECT_EQ(st, 1) << msg;
  EXPECT_NE(msg.find("disk full?): nothing was computed"), std::string::npos) << msg;
  EXPECT_EQ(access(out.c_str(), F_OK), -1) << "a broken file was left behind";
  sh(cmd, &st);
  EXPECT_EQ(st, 0);
  EXPECT_NO_THROW(load_model(out));
  std::remove(out.c_str());
}

// A full disk at any point of a run with the fixed-vertex columns: every file size limit
// around the final size either completes a loadable model or fails with a clear error,
// and a rerun with room then completes the same model - no limit leaves a file that
// HDF5 cannot open (the end of a run used to grow the file, for gravity and checksums).
TEST(Resume, FullDiskAtAnySizeNeverLeavesABrokenFile) {
  const std::string ref = "/tmp/dgf_test_diskref.h5", out = "/tmp/dgf_test_disksweep.h5";
  std::remove(ref.c_str());
  int st = 0;
  sh(kPre + " --fixed-columns --output " + ref, &st);
  ASSERT_EQ(st, 0);
  const GFModel want = load_model(ref);
  std::ifstream f(ref, std::ios::binary | std::ios::ate);
  const long kib = static_cast<long>(f.tellg()) / 1024;
  int failed = 0;
  for (long limit = kib - 6; limit <= kib + 1; ++limit) {
    std::remove(out.c_str());
    const std::string cmd = kPre + " --fixed-columns --output " + out;
    const std::string msg =
        sh("bash -c \"trap '' XFSZ; ulimit -f " + std::to_string(limit) + "; " + cmd + "\"", &st);
    if (st != 0) {
      ++failed;
      EXPECT_EQ(st, 1) << "limit " << limit << " KiB: " << msg;
      EXPECT_NE(msg.find("disk full?"), std::string::npos) << "limit " << limit << " KiB: " << msg;
      sh(cmd, &st);  // room again: resume or start afresh
      ASSERT_EQ(st, 0) << "limit " << limit << " KiB: the rerun failed";
    }
    GFModel got;
    ASSERT_NO_THROW(got = load_model(out)) << "limit " << limit << " KiB";
    EXPECT_EQ(max_diff(got.xi_pp, want.xi_pp), 0) << "limit " << limit;
    EXPECT_EQ(max_diff(got.xi_pu, want.xi_pu), 0) << "limit " << limit;
    EXPECT_EQ((got.gravity_pp - want.gravity_pp).cwiseAbs().maxCoeff(), 0) << "limit " << limit;
  }
  EXPECT_GT(failed, 0) << "no limit was tight enough to fail";
  std::remove(out.c_str());
  std::remove(ref.c_str());
}
