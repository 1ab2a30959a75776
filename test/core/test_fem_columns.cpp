// The Schur and forward column methods (free_dof_solver.h) against the column solves:
// the same GF columns from the same volume mesh, through a differently ordered
// factorisation and a dense inverse (Schur) or products of reach-restricted forward
// solves (forward) instead of full sparse solves, for every kind of column
// precompute_fem makes; shards merged, resume and refusals.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>

#include "deformable_gf/io/model_file.h"
#include "fixtures.h"
#include "tool_run.h"

using namespace deformable_gf;

namespace {

// max |a - b| / max |b|
double rel_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  EXPECT_EQ(a.rows(), b.rows());
  EXPECT_EQ(a.cols(), b.cols());
  if (a.rows() != b.rows() || a.cols() != b.cols()) return 1;
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}
double rel_diff(const GFMatrix& a, const GFMatrix& b) { return rel_diff(a.to_double(), b.to_double()); }

struct Both {
  GFModel schur, solves;  // `schur`: the method under test (Schur or forward)
  FemReport schur_rep, solves_rep;
};

constexpr FemColumnMethod kMethods[] = {FemColumnMethod::Schur, FemColumnMethod::Forward};

Both both_methods(const TriangleMesh& mesh, FemOptions opt, FemColumnMethod method) {
  opt.precision = GFPrecision::Float64;
  Both b;
  opt.column_method = method;
  b.schur = precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, opt, &b.schur_rep);
  opt.column_method = FemColumnMethod::Solves;
  b.solves = precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, opt, &b.solves_rep);
  EXPECT_EQ(b.schur_rep.column_method, fem_column_method_name(method));
  EXPECT_EQ(b.solves_rep.column_method, "solves");
  EXPECT_EQ(b.schur_rep.tet_nodes, b.solves_rep.tet_nodes) << "not the same volume mesh";
  return b;
}

void expect_same_columns(const Both& b) {
  EXPECT_EQ(b.schur.columns, b.solves.columns);
  EXPECT_EQ(b.schur.column_level, b.solves.column_level);
  EXPECT_LT(rel_diff(b.schur.xi_pp, b.solves.xi_pp), 1e-10);
  EXPECT_LT(rel_diff(b.schur.xi_up, b.solves.xi_up), 1e-10);
  EXPECT_LT(rel_diff(b.schur.gravity_pp, b.solves.gravity_pp), 1e-10);
  EXPECT_LT(rel_diff(b.schur.gravity_up, b.solves.gravity_up), 1e-10);
  EXPECT_EQ(b.schur.has_fixed_columns(), b.solves.has_fixed_columns());
  if (b.solves.has_fixed_columns()) {
    EXPECT_LT(rel_diff(b.schur.xi_pu, b.solves.xi_pu), 1e-10);
    EXPECT_LT(rel_diff(b.schur.xi_uu, b.solves.xi_uu), 1e-10);
  }
}

}  // namespace

// Every column, the fixed-vertex columns and gravity on a mesh with interior nodes: the
// kept block holds the free surface DOFs and the interior DOFs coupled to the support.
TEST(FemColumns, AllColumnsFixedColumnsAndGravityEqualColumnSolves) {
  const TriangleMesh mesh = nodule(3).mesh;
  FemOptions opt;
  // linear: the kept-block bounds below count interior nodes, and quadratic tets put most
  // nodes on the surface (midside nodes)
  opt.element = ElementOrder::Linear;
  opt.fixed_columns = true;
  for (FemColumnMethod method : kMethods) {
    SCOPED_TRACE(fem_column_method_name(method));
    const Both b = both_methods(mesh, opt, method);
    ASSERT_GT(b.schur_rep.tet_nodes, mesh.num_vertices() + 50) << "too few interior nodes for a real Schur complement";
    const int free3 = 3 * static_cast<int>(b.schur.free.size());
    EXPECT_GT(b.schur_rep.kept_dofs, free3);                       // and support-coupled interior DOFs
    EXPECT_LT(b.schur_rep.kept_dofs, 3 * b.schur_rep.tet_nodes / 2);  // but not the interior
    expect_same_columns(b);
    // forward mirrors the rows reciprocity gives (every point GF in one run)
    EXPECT_EQ(b.schur_rep.mirrored, method == FemColumnMethod::Forward);
    EXPECT_FALSE(b.solves_rep.mirrored);
    // the provenance says which method made the columns
    EXPECT_NE(b.schur.provenance.details.find(method == FemColumnMethod::Schur ? "Schur complement" : "forward solves"),
              std::string::npos)
        << b.schur.provenance.details;
    EXPECT_EQ(b.solves.provenance.details.find("Schur"), std::string::npos) << b.solves.provenance.details;
    EXPECT_EQ(b.solves.provenance.details.find("forward"), std::string::npos) << b.solves.provenance.details;
  }
}

TEST(FemColumns, ContactableSubsetAndHierarchicalColumnsEqualColumnSolves) {
  const SubdivisionHierarchy h = nodule(3);
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  for (FemColumnMethod method : kMethods) {
    SCOPED_TRACE(fem_column_method_name(method));
    FemOptions opt;
    opt.columns.vertices = test::top_vertices(*f.model, 20);
    {
      SCOPED_TRACE("contactable subset");
      const Both b = both_methods(h.mesh, opt, method);
      EXPECT_EQ(b.schur.columns.size(), 20u);
      EXPECT_FALSE(b.schur_rep.mirrored);
      expect_same_columns(b);
    }
    opt.columns.vertices.clear();
    opt.hierarchy = std::make_shared<const HierarchicalBasis>(h);
    for (int level : {0, 1}) {
      SCOPED_TRACE("hierarchical level " + std::to_string(level));
      opt.hierarchical_level = level;
      const Both b = both_methods(h.mesh, opt, method);
      EXPECT_FALSE(b.schur.columns.empty());
      EXPECT_EQ(b.schur.column_level[b.schur.columns[0]], level);
      expect_same_columns(b);
    }
  }
}

// Quadratic tets: loads and read-outs on surface midside nodes, held midside nodes.
TEST(FemColumns, QuadraticTetsEqualColumnSolves) {
  FemOptions opt;
  opt.element = ElementOrder::Quadratic;
  opt.fixed_columns = true;
  for (FemColumnMethod method : kMethods) {
    SCOPED_TRACE(fem_column_method_name(method));
    const Both b = both_methods(nodule(2).mesh, opt, method);
    EXPECT_GT(b.schur_rep.kept_dofs, 2 * 3 * static_cast<int>(b.schur.free.size()));  // midside nodes kept too
    expect_same_columns(b);
  }
}

// Two separate bodies: the Schur complement is block diagonal (its factor has structural
// zeros), and the kept DOFs must still be ordered last; the forward solves' elimination
// tree is a forest (a root per body).
TEST(FemColumns, TwoBodiesEqualColumnSolves) {
  const TriangleMesh one = nodule(2).mesh;
  TriangleMesh two;
  const int n = one.num_vertices();
  two.vertices.resize(3, 2 * n);
  two.vertices << one.vertices, (one.vertices.colwise() + Eigen::Vector3d(0.2, 0, 0));
  two.faces.resize(3, 2 * one.faces.cols());
  two.faces << one.faces, (one.faces.array() + n).matrix();
  std::vector<int> fixed = nodule_fixed_vertices(one);
  for (int v : nodule_fixed_vertices(one)) fixed.push_back(v + n);
  FemOptions opt;
  opt.precision = GFPrecision::Float64;
  opt.fixed_columns = true;
  opt.column_method = FemColumnMethod::Solves;
  const GFModel solves = precompute_fem(two, fixed, 0.4, opt);
  for (FemColumnMethod method : kMethods) {
    SCOPED_TRACE(fem_column_method_name(method));
    opt.column_method = method;
    const GFModel schur = precompute_fem(two, fixed, 0.4, opt);
    EXPECT_LT(rel_diff(schur.xi_pp, solves.xi_pp), 1e-10);
    EXPECT_LT(rel_diff(schur.xi_up, solves.xi_up), 1e-10);
    EXPECT_LT(rel_diff(schur.xi_pu, solves.xi_pu), 1e-10);
    EXPECT_LT(rel_diff(schur.gravity_pp, solves.gravity_pp), 1e-10);
  }
}

// In-process shards (each its own factorisation and Schur inverse or reads' forward
// solves) joined by the sink equal one column-solve run.
TEST(FemColumns, ShardsEqualOneRun) {
  const TriangleMesh mesh = nodule(2).mesh;
  FemOptions ref_opt;
  ref_opt.precision = GFPrecision::Float64;
  ref_opt.column_method = FemColumnMethod::Solves;
  const GFModel ref = precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, ref_opt);
  const Eigen::MatrixXd ref_pp = ref.xi_pp.to_double(), ref_up = ref.xi_up.to_double();
  for (FemColumnMethod method : kMethods) {
    SCOPED_TRACE(fem_column_method_name(method));
    Eigen::MatrixXd pp = Eigen::MatrixXd::Constant(ref_pp.rows(), ref_pp.cols(), NAN);
    Eigen::MatrixXd up = Eigen::MatrixXd::Constant(ref_up.rows(), ref_up.cols(), NAN);
    for (int k = 0; k < 3; ++k) {
      FemOptions opt;
      opt.precision = GFPrecision::Float64;
      opt.column_method = method;
      opt.block_columns = 12;
      opt.columns.shard = k;
      opt.columns.shards = 3;
      opt.columns.sink = [&](int first, const Eigen::MatrixXd& bp, const Eigen::MatrixXd& bu) {
        pp.middleCols(3 * first, bp.cols()) = bp;
        up.middleCols(3 * first, bu.cols()) = bu;
      };
      FemReport rep;
      precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, opt, &rep);
      EXPECT_EQ(rep.column_method, fem_column_method_name(method));
      EXPECT_FALSE(rep.mirrored);  // a share has no earlier blocks to mirror
    }
    ASSERT_FALSE(pp.hasNaN() || up.hasNaN()) << "the shards left columns out";
    EXPECT_LT(rel_diff(pp, ref_pp), 1e-10);
    EXPECT_LT(rel_diff(up, ref_up), 1e-10);
    // resuming: the columns already done are not there to mirror from, so every row is computed
    FemOptions opt;
    opt.precision = GFPrecision::Float64;
    opt.column_method = method;
    opt.block_columns = 12;
    const int done = 7;
    opt.columns.done = [&](int i) { return i < done; };
    pp.setConstant(NAN);
    opt.columns.sink = [&](int first, const Eigen::MatrixXd& bp, const Eigen::MatrixXd&) {
      pp.middleCols(3 * first, bp.cols()) = bp;
    };
    FemReport rep;
    precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, opt, &rep);
    EXPECT_FALSE(rep.mirrored);
    EXPECT_EQ(rep.resumed_columns, 3 * done);
    const Eigen::Index rest = pp.cols() - 3 * done;
    ASSERT_FALSE(pp.rightCols(rest).hasNaN());
    EXPECT_LT(rel_diff(Eigen::MatrixXd(pp.rightCols(rest)), Eigen::MatrixXd(ref_pp.rightCols(rest))), 1e-10);
  }
}

// The tool: Schur shards merged equal a column-solve run, and so does a forward run;
// files of two methods are not mixed, neither by resuming nor by merging.
TEST(FemColumns, ToolShardsMergeAndMethodsAreNotMixed) {
  const std::string pre = std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 2 --quiet --precision float64";
  const std::string single = "/tmp/dgf_schur_single.h5", s0 = "/tmp/dgf_schur_s0.h5", s1 = "/tmp/dgf_schur_s1.h5",
                    merged = "/tmp/dgf_schur_merged.h5", other = "/tmp/dgf_schur_other.h5";
  for (const auto& p : {single, s0, s1, merged, other}) std::remove(p.c_str());
  auto r = test::run(pre + " --fem-columns solves --fixed-columns --output " + single);
  ASSERT_EQ(r.status, 0) << r.output;
  r = test::run(pre + " --fem-columns schur --fixed-columns --shard 0/2 --output " + s0);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("by schur"), std::string::npos) << r.output;
  r = test::run(pre + " --fem-columns schur --shard 1/2 --output " + s1);
  ASSERT_EQ(r.status, 0) << r.output;
  r = test::run(std::string(DGF_GF_MERGE) + " " + merged + " " + s0 + " " + s1);
  ASSERT_EQ(r.status, 0) << r.output;
  const GFModel ref = load_model(single), got = load_model(merged);
  EXPECT_LT(rel_diff(got.xi_pp, ref.xi_pp), 1e-10);
  EXPECT_LT(rel_diff(got.xi_up, ref.xi_up), 1e-10);
  EXPECT_LT(rel_diff(got.xi_pu, ref.xi_pu), 1e-10);
  EXPECT_LT(rel_diff(got.xi_uu, ref.xi_uu), 1e-10);
  EXPECT_LT(rel_diff(got.gravity_pp, ref.gravity_pp), 1e-10);
  // the forward column method from the tool, and the default (auto) takes it for every column
  for (const std::string method : {" --fem-columns forward", ""}) {
    r = test::run(pre + method + " --fixed-columns --output " + other);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("by forward"), std::string::npos) << r.output;
    const GFModel fwd = load_model(other);
    EXPECT_LT(rel_diff(fwd.xi_pp, ref.xi_pp), 1e-10);
    EXPECT_LT(rel_diff(fwd.xi_pu, ref.xi_pu), 1e-10);
    std::remove(other.c_str());
  }
  // a column-solve shard does not join Schur shards
  r = test::run(pre + " --fem-columns solves --shard 1/2 --output " + other);
  ASSERT_EQ(r.status, 0) << r.output;
  r = test::run(std::string(DGF_GF_MERGE) + " " + merged + " " + s0 + " " + other);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("different column method"), std::string::npos) << r.output;
  // and a Schur partial file is not resumed by column solves (refused before meshing)
  r = test::run(pre + " --fem-columns solves --fixed-columns --shard 0/2 --output " + s0);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("partial model of another problem (different column method"), std::string::npos)
      << r.output;
  for (const auto& p : {single, s0, s1, merged, other}) std::remove(p.c_str());
}

// A float32 model keeps the reads' forward solutions y_a in float. Every product is
// accumulated in double, so a column entry y_a . y_b errs by at most 2^-23 |y_a||y_b| =
// 2^-23 sqrt(R_aa R_bb) (R = G^T K_ff^-1 G; Xi's column b is a_b R_b, a_b its vertex's
// area), before its own float32 rounding (2^-24 |Xi_ab|).
TEST(FemColumns, Float32ModelsKeepTheForwardSolutionsInFloatWithinTheirRoundingBound) {
  const TriangleMesh mesh = nodule(3).mesh;
  FemOptions opt;
  opt.element = ElementOrder::Linear;
  opt.fixed_columns = true;
  opt.column_method = FemColumnMethod::Solves;
  opt.precision = GFPrecision::Float64;
  const GFModel ref = precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, opt);
  opt.column_method = FemColumnMethod::Forward;
  FemReport rep64, rep32;
  precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, opt, &rep64);
  opt.precision = GFPrecision::Float32;
  const GFModel m = precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, opt, &rep32);
  ASSERT_EQ(rep32.column_method, "forward");
  EXPECT_TRUE(rep32.mirrored);  // and the bound holds for the mirrored entries too
  // half the store, and a double chunk of the reads while they are formed
  EXPECT_GT(rep64.dense_bytes, 0);
  EXPECT_LT(rep32.dense_bytes, 0.85 * rep64.dense_bytes);
  EXPECT_GE(rep32.dense_bytes, 0.5 * rep64.dense_bytes);

  const Eigen::MatrixXd X = m.xi_pp.to_double(), R = ref.xi_pp.to_double();
  ASSERT_EQ(X.rows(), R.rows());
  ASSERT_EQ(X.cols(), R.cols());
  const double u = std::ldexp(1.0, -24);
  const auto area = [&](Eigen::Index dof) { return ref.areas(ref.free[dof / 3]); };
  double worst = 0;  // largest error over its bound
  for (Eigen::Index b = 0; b < R.cols(); ++b)
    for (Eigen::Index a = 0; a < R.rows(); ++a) {
      const double bound = 2 * u * std::sqrt(R(a, a) * R(b, b) * area(b) / area(a)) + u * std::abs(R(a, b));
      worst = std::max(worst, std::abs(X(a, b) - R(a, b)) / bound);
    }
  EXPECT_LT(worst, 1.0);
  EXPECT_GT(worst, 0.0);  // rounded: not the double columns
  // the support reactions and the gravity load through the same reads
  EXPECT_LT(rel_diff(m.xi_up, ref.xi_up), 1e-6);
  EXPECT_LT(rel_diff(m.xi_uu, ref.xi_uu), 1e-6);
  EXPECT_LT(rel_diff(m.gravity_pp, ref.gravity_pp), 1e-6);
  EXPECT_LT(rel_diff(m.gravity_up, ref.gravity_up), 1e-6);
}

// The memory rules (Schur: 16 bytes per kept DOF squared; forward: its reads' forward
// solutions) against the limit, and auto's choice.
TEST(FemColumns, RefusedOrAvoidedWhenTheDenseBlockDoesNotFit) {
  EXPECT_DOUBLE_EQ(schur_dense_bytes(1000), 16e6);
  std::string note;
  // auto: forward for a whole list of at least a quarter as many columns as reads
  EXPECT_EQ(choose_column_method(FemColumnMethod::Auto, 16e6, 1000, 400, 100, false, &note), FemColumnMethod::Forward);
  EXPECT_TRUE(note.empty()) << note;
  EXPECT_EQ(choose_column_method(FemColumnMethod::Auto, 16e6, 1000, 400, 99, false, &note), FemColumnMethod::Solves);
  EXPECT_NE(note.find("99 columns for 400 reads"), std::string::npos) << note;
  EXPECT_EQ(choose_column_method(FemColumnMethod::Auto, 16e6, 1000, 400, 1000, true, &note), FemColumnMethod::Solves);
  EXPECT_NE(note.find("a share of the column list"), std::string::npos) << note;
  // given methods are kept; Schur only within the limit
  EXPECT_EQ(choose_column_method(FemColumnMethod::Schur, 16e6, 1000, 400, 1, true, &note), FemColumnMethod::Schur);
  EXPECT_EQ(choose_column_method(FemColumnMethod::Forward, 1, 1000, 400, 1, true, &note), FemColumnMethod::Forward);
  EXPECT_EQ(choose_column_method(FemColumnMethod::Solves, 1, 1000, 400, 1000, false, &note), FemColumnMethod::Solves);
  test::expect_msg([] { choose_column_method(FemColumnMethod::Schur, 16e6 - 1, 1000, 400, 1000, false, nullptr); },
                   "the Schur column method needs 15 MiB");
  const TriangleMesh mesh = nodule(2).mesh;
  FemOptions opt;
  opt.dense_memory_limit = 1e4;
  opt.column_method = FemColumnMethod::Schur;
  test::expect_msg([&] { precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, opt); },
                   "the Schur column method needs");
  opt.column_method = FemColumnMethod::Forward;
  test::expect_msg([&] { precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, opt); },
                   "the forward column method needs");
  // auto falls back to the column solves, and says why
  opt.column_method = FemColumnMethod::Auto;
  FemReport rep;
  precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, opt, &rep);
  EXPECT_EQ(rep.column_method, "solves");
  EXPECT_NE(rep.column_note.find("given limit of 0 MiB: column solves instead"), std::string::npos) << rep.column_note;
  // and without a limit takes the forward solves for every column
  opt.dense_memory_limit = 0;
  precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, opt, &rep);
  EXPECT_EQ(rep.column_method, "forward") << rep.column_note;
  test::expect_msg([] { parse_fem_column_method("dense"); }, "auto, schur, solves or forward, got 'dense'");
}
