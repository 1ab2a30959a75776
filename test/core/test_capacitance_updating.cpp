// Sequential capacitance inverse updating (thesis 2.3) against fresh inversions.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <random>
#include <set>

#include "deformable_gf/capacitance/principal_inverse.h"
#include "deformable_gf/cma/capacitance_solver.h"
#include "fixtures.h"

using namespace deformable_gf;

namespace {

Eigen::MatrixXd random_matrix(int n, bool spd, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::MatrixXd A(n, n);
  for (Eigen::Index i = 0; i < A.size(); ++i) A.data()[i] = g(rng);
  if (spd) return A * A.transpose() / n + 0.5 * Eigen::MatrixXd::Identity(n, n);
  return A / std::sqrt(static_cast<double>(n)) + 3.0 * Eigen::MatrixXd::Identity(n, n);
}

PrincipalInverse::BlockFn lookup(const Eigen::MatrixXd& M) {
  return [&M](const std::vector<Eigen::Index>& r, const std::vector<Eigen::Index>& c) {
    return Eigen::MatrixXd(M(r, c));
  };
}

// A cost model under which updating always wins, so that the update formulae are
// what the tests exercise.
CostModel always_update() {
  CostModel c;
  c.c3 = 1.0;
  c.d1 = c.d3 = c.d0 = 0.0;
  return c;
}

double rel_to_fresh(const Eigen::MatrixXd& M, const PrincipalInverse& inv) {
  const auto& I = inv.indices();
  if (I.empty()) return 0;
  const Eigen::MatrixXd fresh = Eigen::MatrixXd(M(I, I)).inverse();
  return (inv.inverse() - fresh).cwiseAbs().maxCoeff() / fresh.cwiseAbs().maxCoeff();
}

// Random walk of additions and deletions of 3-index blocks (one vertex each).
void random_walk(bool spd, int steps, int max_vertices, double tol, int initial = 0) {
  const int nv = 150;
  const Eigen::MatrixXd M = random_matrix(3 * nv, spd, spd ? 1 : 2);
  PrincipalInverse::Options opt;
  opt.symmetric_positive_definite = spd;
  opt.cost = always_update();
  PrincipalInverse inv(lookup(M), opt);
  std::mt19937 rng(99);
  std::set<int> in;
  std::vector<Eigen::Index> start;
  while (static_cast<int>(in.size()) < initial) {
    const int v = std::uniform_int_distribution<int>(0, nv - 1)(rng);
    if (in.insert(v).second)
      for (int d = 0; d < 3; ++d) start.push_back(3 * v + d);
  }
  inv.reset(start);
  double worst = 0;
  for (int step = 0; step < steps; ++step) {
    std::vector<Eigen::Index> add, rem;
    const int n_add = std::uniform_int_distribution<int>(0, 3)(rng);
    const int n_rem = std::uniform_int_distribution<int>(0, 3)(rng);
    std::vector<int> cur(in.begin(), in.end());
    std::shuffle(cur.begin(), cur.end(), rng);
    for (int k = 0; k < n_rem && k < static_cast<int>(cur.size()) - 1; ++k) {
      for (int d = 0; d < 3; ++d) rem.push_back(3 * cur[k] + d);
      in.erase(cur[k]);
    }
    for (int k = 0; k < n_add && static_cast<int>(in.size()) < max_vertices; ++k) {
      const int v = std::uniform_int_distribution<int>(0, nv - 1)(rng);
      if (in.count(v) || std::count(cur.begin(), cur.begin() + std::min<int>(n_rem, cur.size()), v)) continue;
      in.insert(v);
      for (int d = 0; d < 3; ++d) add.push_back(3 * v + d);
    }
    if (inv.indices().empty()) inv.reset(add);
    else inv.update(add, rem);
    ASSERT_EQ(inv.indices().size(), 3 * in.size());
    if (step % 25 == 0) worst = std::max(worst, rel_to_fresh(M, inv));
  }
  EXPECT_LT(worst, tol);
  EXPECT_LT(inv.last_residual(), 1e-9);
  EXPECT_GT(inv.counters().additions + inv.counters().deletions, steps / 2) << "updates were not used";
}

}  // namespace

TEST(CapacitanceUpdating, SPDRandomWalkMatchesFreshInversion) { random_walk(true, 20000, 60, 1e-10); }

TEST(CapacitanceUpdating, GeneralRandomWalkMatchesFreshInversion) { random_walk(false, 2000, 60, 1e-10); }

TEST(CapacitanceUpdating, LargeSetsStayAccurate) {
  random_walk(true, 300, 150, 1e-10, 100);   // 300 to 450 scalar unknowns
  random_walk(false, 300, 150, 1e-10, 100);
}

TEST(CapacitanceUpdating, DriftGuardRefactors) {
  const Eigen::MatrixXd M = random_matrix(60, true, 3);
  PrincipalInverse::Options opt;
  opt.symmetric_positive_definite = true;
  opt.drift_tolerance = 0.0;  // every update counts as drifted
  opt.cost = always_update();
  PrincipalInverse inv(lookup(M), opt);
  inv.reset({0, 1, 2, 3, 4, 5});
  inv.update({10, 11, 12}, {2});
  EXPECT_EQ(inv.counters().drift_refactorizations, 1);
  EXPECT_LT(rel_to_fresh(M, inv), 1e-12);
}

TEST(CapacitanceUpdating, SingularAdditionIsRefusedNamingTheIndicesAndStateKept) {
  Eigen::MatrixXd M = random_matrix(30, true, 4);
  M.row(7) = M.row(3);  // index 7 duplicates 3: M_{3,7} block singular
  M.col(7) = M.col(3);
  PrincipalInverse::Options opt;
  opt.symmetric_positive_definite = true;
  PrincipalInverse inv(lookup(M), opt);
  inv.reset({1, 3, 5});
  const Eigen::MatrixXd before = inv.inverse();
  try {
    inv.update({7}, {});
    FAIL() << "singular capacitance accepted";
  } catch (const SingularCapacitanceError& e) {
    EXPECT_NE(std::string(e.what()).find("7"), std::string::npos) << e.what();
  }
  EXPECT_EQ(inv.indices(), (std::vector<Eigen::Index>{1, 3, 5}));
  EXPECT_EQ(inv.inverse(), before);
  EXPECT_THROW(inv.reset({3, 7}), SingularCapacitanceError);
}

TEST(CapacitanceUpdating, SolverWithUpdatesEqualsFreshSolverOnFem) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  auto model = f.model;
  CapacitanceSolver updated(model, 1e4);
  std::mt19937 rng(5);
  std::vector<int> S;
  for (int step = 0; step < 60; ++step) {
    // slide a contact window over the free vertices: some leave, some join
    std::vector<int> next;
    for (int v : S) if (std::uniform_real_distribution<double>()(rng) < 0.8) next.push_back(v);
    for (int k = 0; k < 3; ++k) {
      const int v = model->free[std::uniform_int_distribution<size_t>(0, model->free.size() - 1)(rng)];
      if (!std::count(next.begin(), next.end(), v)) next.push_back(v);
    }
    S = next;
    updated.set_constraints(S);
    CapacitanceSolver fresh(model, 1e4);
    fresh.set_constraints(S);
    Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Random(3, S.size()) * 1e-3;
    const ContactSolution a = updated.solve(u), b = fresh.solve(u);
    ASSERT_LT((a.tractions - b.tractions).norm(), 1e-10 * b.tractions.norm()) << "step " << step;
    ASSERT_LT((a.force - b.force).norm(), 1e-10 * b.force.norm() + 1e-300);
  }
  EXPECT_GT(updated.inverse_counters().additions, 10);
  EXPECT_GT(updated.inverse_counters().deletions, 10);
  EXPECT_LT(updated.inverse_residual(), 1e-9);
}

TEST(CapacitanceUpdating, CostModelRefactorsWhenMostOfTheSetChanges) {
  const Eigen::MatrixXd M = random_matrix(90, true, 6);
  PrincipalInverse::Options opt;
  opt.symmetric_positive_definite = true;
  PrincipalInverse inv(lookup(M), opt);
  std::vector<Eigen::Index> I(60);
  for (int i = 0; i < 60; ++i) I[i] = i;
  inv.reset(I);
  inv.update({60, 61, 62}, {0, 1, 2});  // small change: updated
  EXPECT_EQ(inv.counters().refactorizations, 1);
  EXPECT_EQ(inv.counters().additions, 1);
  std::vector<Eigen::Index> rem(I.begin() + 3, I.begin() + 57), add;
  for (int i = 63; i < 90; ++i) add.push_back(i);
  inv.update(add, rem);  // most of the set replaced: refactored
  EXPECT_EQ(inv.counters().refactorizations, 2);
  EXPECT_LT(rel_to_fresh(M, inv), 1e-12);
}

TEST(CostModel, CalibrationFitsThisMachineAndRoundTrips) {
  const CostModel cm = CostModel::calibrate(true, 200);
  EXPECT_TRUE(cm.calibrated);
  EXPECT_GT(cm.refactor_seconds(300), 0);
  EXPECT_GE(cm.c3, 0);
  EXPECT_GE(cm.c2, 0);
  EXPECT_GE(cm.d1, 0);
  // predictions grow with size (timings themselves are checked by the benchmark, not here)
  EXPECT_LT(cm.refactor_seconds(60), cm.refactor_seconds(240));
  EXPECT_LT(cm.update_seconds(60, 3, 3), cm.update_seconds(240, 3, 3));
  cm.save("/tmp/dgf_cost_model.txt", true);
  const CostModel back = CostModel::load("/tmp/dgf_cost_model.txt", true);
  EXPECT_EQ(back.c3, cm.c3);
  EXPECT_EQ(back.d1, cm.d1);
  EXPECT_THROW(CostModel::load("/tmp/dgf_cost_model.txt", false), std::runtime_error);
  EXPECT_THROW(CostModel::load("/nonexistent", true), std::runtime_error);
}

TEST(InverseCache, RepeatedContactSequenceHitsAndMemoryStaysBounded) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  CapacitanceSolver cma(f.model, 1e4);
  const size_t bound = 40 * 1024;  // about two of the larger inverses
  cma.set_inverse_cache(bound, 2);
  std::vector<std::vector<int>> sets;
  for (int k = 0; k < 6; ++k) {
    std::vector<int> S;
    for (int j = 0; j < 5 + 3 * k; ++j) S.push_back(f.model->free[(7 * j + 11 * k) % f.model->free.size()]);
    std::sort(S.begin(), S.end());
    S.erase(std::unique(S.begin(), S.end()), S.end());
    sets.push_back(S);
  }
  for (int pass = 0; pass < 3; ++pass)
    for (const auto& S : sets) {
      cma.set_constraints(S);
      const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, S.size(), -1e-3);
      CapacitanceSolver fresh(f.model, 1e4);
      fresh.set_constraints(S);
      ASSERT_LT((cma.solve(u).tractions - fresh.solve(u).tractions).norm(), 1e-10 * fresh.solve(u).tractions.norm());
      ASSERT_LE(cma.inverse_cache()->bytes_beyond_nursery(), bound);
      ASSERT_LE(cma.inverse_cache()->entries(), 6u);
    }
  const auto& c = cma.inverse_cache()->counters();
  EXPECT_GT(c.hits, 0) << "a repeated sequence must hit the cache";
  EXPECT_GT(c.evictions, 0) << "the bound must have forced evictions";
  // 4 nursery entries of at most 57 scalar unknowns (8 bytes each) beyond the bound
  EXPECT_LE(cma.inverse_cache()->bytes(), bound + 2 * (57 * 57 * 8 + 57 * 8));
}

TEST(CapacitanceUpdating, GeneralLuPathEqualsTheSymmetricPathOnTheSameGFs) {
  // The same GFs declared non-reciprocal (as BEM or measured models are) take the LU path.
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  auto general = std::make_shared<GFModel>(*f.model);
  general->provenance.method = "measured";
  general->reciprocal_gf = false;
  ASSERT_FALSE(general->reciprocal());
  CapacitanceSolver spd(f.model, 1e4), lu(general, 1e4);
  std::vector<int> S;
  for (int step = 0; step < 20; ++step) {
    S.push_back(f.model->free[(37 * step) % f.model->free.size()]);
    if (step % 3 == 2) S.erase(S.begin());
    spd.set_constraints(S);
    lu.set_constraints(S);
    const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, S.size(), -1e-3);
    const Eigen::Matrix3Xd a = spd.solve(u).tractions, b = lu.solve(u).tractions;
    ASSERT_LT((a - b).norm(), 1e-10 * a.norm()) << "step " << step;
  }
  EXPECT_GT(lu.inverse_counters().additions, 0);
}

// Precision-aware singularity: an added block whose Schur complement is a few float32
// roundoffs of its scale is noise when the GFs are float32 and real when they are double.
TEST(CapacitanceUpdating, SchurPivotThresholdFollowsStoragePrecision) {
  Eigen::MatrixXd M = random_matrix(30, true, 8);
  const double delta = 3e-7;  // index 7 = index 3 up to a relative 3e-7 on its diagonal
  M.row(7) = M.row(3);
  M.col(7) = M.col(3);
  M(7, 7) = M(3, 3) * (1 + delta);
  for (double u : {0x1p-24, 0x1p-53}) {
    PrincipalInverse::Options opt;
    opt.symmetric_positive_definite = true;
    opt.cost = always_update();
    opt.min_rcond = PrincipalInverse::min_rcond_for(u);
    PrincipalInverse inv(lookup(M), opt);
    inv.reset({1, 3, 5});
    if (u > 1e-10) {
      EXPECT_THROW(inv.update({7}, {}), SingularCapacitanceError) << "float32 threshold accepted a noise pivot";
      EXPECT_EQ(inv.indices(), (std::vector<Eigen::Index>{1, 3, 5}));
      EXPECT_LT(rel_to_fresh(M, inv), 1e-12);
    } else {
      inv.update({7}, {});
      EXPECT_LT(rel_to_fresh(M, inv), 1e-6) << "double threshold";  // cond ~ 1/delta
    }
  }
  EXPECT_GT(PrincipalInverse::min_rcond_for(0x1p-24), 1e-7);
  EXPECT_EQ(PrincipalInverse::min_rcond_for(0x1p-53), 1e-13);
}

// The solver picks the threshold from its model's GF precision and names the vertex
// whose addition made the capacitance singular; the previous set stays in force.
TEST(CapacitanceUpdating, NearlyDependentVertexRefusedOnFloatModelNamingIt) {
  for (GFPrecision precision : {GFPrecision::Float32, GFPrecision::Float64}) {
    const auto& f = test::nodule_fixture(3, precision);
    auto m = std::make_shared<GFModel>(*f.model);
    const int A = m->free[10], B = m->free[11];
    const Eigen::Index a = 3 * m->free_index()[A], b = 3 * m->free_index()[B];
    Eigen::MatrixXd X = m->xi_pp.to_double();
    // vertex B responds and is seen as A, up to a relative 3e-7 on its own block
    X.block(0, b, X.rows(), 3) = X.block(0, a, X.rows(), 3);
    X.block(b, 0, 3, X.cols()) = X.block(a, 0, 3, X.cols());
    X.block<3, 3>(b, b) = X.block<3, 3>(a, a) * (1 + 3e-7);
    m->xi_pp = GFMatrix(X, precision);
    m->areas(B) = m->areas(A);
    CapacitanceSolver cma(m, 1e4);
    cma.set_constraints({A});
    if (precision == GFPrecision::Float32) {
      try {
        cma.set_constraints({A, B});
        FAIL() << "a float32 noise pivot was accepted";
      } catch (const SingularCapacitanceError& e) {
        EXPECT_NE(std::string(e.what()).find("adding vertices [" + std::to_string(B) + "]"), std::string::npos)
            << e.what();
      }
      EXPECT_EQ(cma.constrained(), std::vector<int>{A});
      CapacitanceSolver fresh(m, 1e4);
      fresh.set_constraints({A});
      const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, 1, 1e-4);
      EXPECT_LT((cma.solve(u).force - fresh.solve(u).force).norm(), 1e-10 * fresh.solve(u).force.norm());
    } else {
      EXPECT_NO_THROW(cma.set_constraints({A, B}));
    }
  }
}
