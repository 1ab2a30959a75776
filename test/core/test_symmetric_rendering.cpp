// An indefinite compression rendered from its symmetric part (GFModel::render_symmetric_part,
// set by the load-time health check under IndefinitePolicy::Symmetrize): the fast-summation
// CMA against a dense CMA on the symmetric part of the decompressed GFs, formed here with
// Eigen; a contact set whose symmetric part Eigen finds indefinite is softened by the least
// raise of its own compliances, fresh and by updating; the forces rendered are
// conservative and do positive work, where the stored (unsymmetrised) compression on the
// same set gains energy.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/model/model_health.h"
#include "deformable_gf/multires/fast_summation_solver.h"
#include "definite_fixtures.h"

namespace deformable_gf {
namespace {

using namespace test;

constexpr double kG = 1e4;

struct IndefiniteCase {
  GFModel dense;  // the definite model that was compressed
  SubdivisionHierarchy h;
  std::shared_ptr<WaveletGF> w;
  Eigen::MatrixXd M;  // decompressed compliance Xi D_a^-1 (scalar free order)
};

const IndefiniteCase& indefinite_case() {
  static const IndefiniteCase c = [] {
    IndefiniteCase k{ill_conditioned_nodule(), nodule(3), nullptr, {}};
    CompressOptions o;
    o.epsilon = 0.1;
    k.w = compress_gf(k.dense, k.h, o);
    k.M = compliance_of(decompressed(k.dense, k.h, *k.w), k.dense);
    return k;
  }();
  return c;
}

std::shared_ptr<const GFModel> wavelet_only(const IndefiniteCase& c, bool symmetric) {
  GFModel m = attach_wavelet_gf(c.dense, c.h, c.w);
  m.render_symmetric_part = symmetric;
  return std::make_shared<const GFModel>(std::move(m));
}

std::vector<Eigen::Index> scalars(const GFModel& m, const std::vector<int>& vertices) {
  std::vector<Eigen::Index> s;
  for (int v : vertices)
    for (int k = 0; k < 3; ++k) s.push_back(3 * m.free_index()[v] + k);
  return s;
}

Eigen::MatrixXd principal(const Eigen::MatrixXd& A, const std::vector<Eigen::Index>& s) {
  Eigen::MatrixXd B(s.size(), s.size());
  for (size_t j = 0; j < s.size(); ++j)
    for (size_t i = 0; i < s.size(); ++i) B(i, j) = A(s[i], s[j]);
  return B;
}

bool definite(const Eigen::MatrixXd& A) {
  return Eigen::LLT<Eigen::MatrixXd>(0.5 * (A + A.transpose())).info() == Eigen::Success;
}

// Vertices in decreasing weight in the lowest mode of sym(M); `bad` the shortest prefix
// whose symmetric part is indefinite, `good` the prefix one shorter (definite by
// minimality). A superset of an indefinite set is indefinite (interlacing): bisection.
struct Sets {
  std::vector<int> good, bad;
};

const Sets& sets_around_the_lowest_mode(const IndefiniteCase& c) {
  static const Sets sets = [&] {
    const GFModel& m = c.dense;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (c.M + c.M.transpose()));
    const Eigen::VectorXd v = es.eigenvectors().col(0);
    std::vector<int> order(m.free.size());
    std::iota(order.begin(), order.end(), 0);
    auto weight = [&](int p) { return v.segment<3>(3 * p).squaredNorm(); };
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return weight(a) > weight(b); });
    auto prefix = [&](size_t k) {
      std::vector<int> out;
      for (size_t i = 0; i < k; ++i) out.push_back(m.free[order[i]]);
      return out;
    };
    auto indefinite = [&](size_t k) { return !definite(principal(c.M, scalars(m, prefix(k)))); };
    Sets out;
    size_t lo = 0, hi = order.size();  // prefix(lo) definite (or empty), prefix(hi) indefinite
    if (!indefinite(hi)) return out;
    while (hi - lo > 1) {
      const size_t mid = (lo + hi) / 2;
      (indefinite(mid) ? hi : lo) = mid;
    }
    out.bad = prefix(hi);
    out.good = prefix(lo);
    return out;
  }();
  return sets;
}

Eigen::Matrix3Xd field(size_t n, int seed) {
  Eigen::Matrix3Xd u(3, n);
  for (size_t i = 0; i < n; ++i)
    u.col(i) << 1e-4 * std::sin(1.0 + seed + i), 1e-4 * std::cos(2.0 * seed + i), -2e-4 - 1e-4 * std::sin(3.0 * i + seed);
  return u;
}

double work(const Eigen::Matrix3Xd& u, const ContactSolution& s) { return (u.array() * s.nodal_forces.array()).sum(); }

TEST(SymmetricRendering, TheCaseIsIndefiniteWithAnIndefiniteContactSet) {
  const IndefiniteCase& c = indefinite_case();
  ASSERT_GT(sym_eigenvalues(compliance_of(c.dense.xi_pp.to_double(), c.dense))(0), 0) << "the input is definite";
  ASSERT_LT(sym_eigenvalues(c.M)(0), 0) << "thresholding made it indefinite";
  const Sets& s = sets_around_the_lowest_mode(c);
  ASSERT_FALSE(s.bad.empty());
  ASSERT_GE(s.good.size(), 1u);
  ASSERT_LT(s.bad.size(), c.dense.free.size()) << "the indefinite set is a proper subset";
  EXPECT_TRUE(definite(principal(c.M, scalars(c.dense, s.good))));
  EXPECT_FALSE(definite(principal(c.M, scalars(c.dense, s.bad))));
}

TEST(SymmetricRendering, SolvesWithTheSymmetricPartOfTheDecompressedCompliance) {
  const IndefiniteCase& c = indefinite_case();
  const Sets& s = sets_around_the_lowest_mode(c);
  ASSERT_FALSE(s.good.empty());
  auto mw = wavelet_only(c, true);
  FastSummationSolver fast(mw, c.h, kG);
  EXPECT_TRUE(fast.symmetric_path());
  EXPECT_FALSE(FastSummationSolver(wavelet_only(c, false), c.h, kG).symmetric_path());
  // the independent reference: a dense model whose Xi_pp is sym(M) D_a, formed with Eigen
  GFModel sym = c.dense;
  Eigen::MatrixXd xi = 0.5 * (c.M + c.M.transpose());
  for (Eigen::Index j = 0; j < xi.cols(); ++j) xi.col(j) *= sym.areas(sym.free[j / 3]);
  sym.xi_pp = GFMatrix(xi, GFPrecision::Float64);
  CapacitanceSolver dense(std::make_shared<const GFModel>(std::move(sym)), kG);
  for (const auto& S : {s.good, std::vector<int>(s.good.begin(), s.good.begin() + (s.good.size() + 1) / 2)}) {
    fast.set_constraints(S);
    dense.set_constraints(S);
    const Eigen::Matrix3Xd u = field(S.size(), 1);
    const ContactSolution a = fast.solve(u), b = dense.solve(u);
    EXPECT_LT((a.tractions - b.tractions).cwiseAbs().maxCoeff(), 1e-9 * b.tractions.cwiseAbs().maxCoeff());
    EXPECT_LT((a.force - b.force).norm(), 1e-9 * b.force.norm());
  }
}

// The dense reference of a softened set: sym(M) D_a with every diagonal entry raised by delta.
std::shared_ptr<const GFModel> softened_reference(const IndefiniteCase& c, double delta) {
  GFModel sym = c.dense;
  Eigen::MatrixXd xi = 0.5 * (c.M + c.M.transpose());
  xi.diagonal() *= 1 + delta;
  for (Eigen::Index j = 0; j < xi.cols(); ++j) xi.col(j) *= sym.areas(sym.free[j / 3]);
  sym.xi_pp = GFMatrix(xi, GFPrecision::Float64);
  return std::make_shared<const GFModel>(std::move(sym));
}

// An indefinite set is softened by the least raise of the own compliances that makes it
// definite (its Jacobi-scaled eigenvalues rise by exactly that fraction), found both
// fresh and when the Schur update from a definite set fails; definite sets met before
// it are not softened, and the raise is kept for the sets after it.
TEST(SymmetricRendering, AnIndefiniteSetIsSoftenedByTheLeastFractionOfItsOwnCompliance) {
  const IndefiniteCase& c = indefinite_case();
  const Sets& s = sets_around_the_lowest_mode(c);
  ASSERT_FALSE(s.bad.empty());
  const Eigen::MatrixXd Mbad = principal(c.M, scalars(c.dense, s.bad));
  const double lambda = scaled_min(Mbad, Mbad);  // Jacobi-scaled, by Eigen
  ASSERT_LT(lambda, 0);
  const double expected = 1.05 * (CapacitanceSolver::kSofteningTarget - lambda);
  const Eigen::Matrix3Xd u = field(s.bad.size(), 2);
  for (bool fresh : {true, false}) {
    FastSummationSolver fast(wavelet_only(c, true), c.h, kG);
    if (!fresh) {
      fast.set_constraints(s.good);  // definite: no softening
      EXPECT_EQ(fast.definiteness_softening(), 0);
    }
    fast.set_constraints(s.bad);
    EXPECT_EQ(fast.constrained(), s.bad);
    EXPECT_EQ(fast.softening_raises(), 1);
    EXPECT_NEAR(fast.definiteness_softening(), expected, 1e-9 * expected);
    // the softened set is definite by Eigen, and the solve is the dense one on it
    Eigen::MatrixXd Mb = principal(c.M, scalars(c.dense, s.bad));
    Mb.diagonal() *= 1 + fast.definiteness_softening();
    EXPECT_GT(scaled_min(Mb, Mb), 0);
    CapacitanceSolver dense(softened_reference(c, fast.definiteness_softening()), kG);
    dense.set_constraints(s.bad);
    const ContactSolution a = fast.solve(u), b = dense.solve(u);
    EXPECT_LT((a.tractions - b.tractions).cwiseAbs().maxCoeff(), 1e-9 * b.tractions.cwiseAbs().maxCoeff());
    // kept for later sets
    fast.set_constraints(s.good);
    EXPECT_NEAR(fast.definiteness_softening(), expected, 1e-9 * expected);
  }
}

// What the softening prevents: on the indefinite set the stored compression (LU path) renders
// a press that does negative work, i.e. a haptic user would gain energy; softened, the same
// press does positive work. The symmetric part on a definite set is conservative
// (u1 . f2 = u2 . f1) and does positive work on every field.
TEST(SymmetricRendering, RenderedForcesAreConservativeAndDoPositiveWork) {
  const IndefiniteCase& c = indefinite_case();
  const Sets& s = sets_around_the_lowest_mode(c);
  ASSERT_FALSE(s.bad.empty());
  const GFModel& m = c.dense;
  FastSummationSolver raw(wavelet_only(c, false), c.h, kG);
  raw.set_constraints(s.bad);
  const std::vector<Eigen::Index> sb = scalars(m, s.bad);
  const Eigen::MatrixXd Mb = principal(c.M, sb);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (Mb + Mb.transpose()));
  ASSERT_LT(es.eigenvalues()(0), 0);
  // nodal forces along the negative mode need the displacement u = M_SS f (up to a positive scale)
  const Eigen::VectorXd uf = Mb * es.eigenvectors().col(0);
  const Eigen::Matrix3Xd u = 1e-4 / uf.cwiseAbs().maxCoeff() * Eigen::Map<const Eigen::Matrix3Xd>(uf.data(), 3, s.bad.size());
  EXPECT_LT(work(u, raw.solve(u)), 0) << "the stored compression gains energy on this set";
  {
    FastSummationSolver softened(wavelet_only(c, true), c.h, kG);
    softened.set_constraints(s.bad);
    EXPECT_GT(work(u, softened.solve(u)), 0) << "softened, the same press does positive work";
  }

  FastSummationSolver sym(wavelet_only(c, true), c.h, kG);
  sym.set_constraints(s.good);
  raw.set_constraints(s.good);
  double raw_asymmetry = 0, sym_asymmetry = 0;
  for (int k = 0; k < 6; ++k) {
    const Eigen::Matrix3Xd u1 = field(s.good.size(), 10 + k), u2 = field(s.good.size(), 20 + 3 * k);
    const ContactSolution a1 = sym.solve(u1), a2 = sym.solve(u2);
    EXPECT_GT(work(u1, a1), 0);
    EXPECT_GT(work(u2, a2), 0);
    const double scale = std::sqrt(work(u1, a1) * work(u2, a2));
    sym_asymmetry = std::max(sym_asymmetry, std::abs(work(u1, a2) - work(u2, a1)) / scale);
    raw_asymmetry = std::max(raw_asymmetry, std::abs(work(u1, raw.solve(u2)) - work(u2, raw.solve(u1))) / scale);
  }
  EXPECT_LT(sym_asymmetry, 1e-9);
  EXPECT_GT(raw_asymmetry, 1e3 * sym_asymmetry) << "the stored compression is not reciprocal";
}

// The load-time check: Refuse throws naming the indefinite compliance; Symmetrize marks a
// wavelet-only model for symmetric rendering and says so, and a copy holding the
// decompressed Xi as well is still refused.
TEST(SymmetricRendering, TheHealthCheckMarksAWaveletOnlyModelUnderSymmetrize) {
  const IndefiniteCase& c = indefinite_case();
  auto probe = wavelet_only(c, false);
  FastSummationSolver blocks(probe, c.h, kG);
  HealthOptions ho;
  ho.gather_pp = [&](const std::vector<Eigen::Index>& r, const std::vector<Eigen::Index>& cc,
                     Eigen::Ref<Eigen::MatrixXd> out) { blocks.gf_pp().gather_into(r, cc, out); };
  ho.gather_up = [&](const std::vector<Eigen::Index>& r, const std::vector<Eigen::Index>& cc,
                     Eigen::Ref<Eigen::MatrixXd> out) { blocks.gf_up().gather_into(r, cc, out); };
  GFModel refused = *probe;
  try {
    check_model_health_for_rendering(refused, IndefinitePolicy::Refuse, ho);
    ADD_FAILURE() << "an indefinite compression was accepted under Refuse";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("indefinite"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(refused.render_symmetric_part);
  GFModel marked = *probe;
  const RenderingCheck r = check_model_health_for_rendering(marked, IndefinitePolicy::Symmetrize, ho);
  EXPECT_EQ(r.verdict, HealthVerdict::Indefinite);
  EXPECT_TRUE(r.symmetrised);
  EXPECT_TRUE(marked.render_symmetric_part);
  EXPECT_NE(r.report.find("symmetric part"), std::string::npos) << r.report;
  GFModel both = with_wavelet_gf(c.dense, c.h, c.w);
  EXPECT_THROW(check_model_health_for_rendering(both, IndefinitePolicy::Symmetrize), std::runtime_error);
}

}  // namespace
}  // namespace deformable_gf
