// Lifted / unlifted linear and butterfly vertex wavelets (thesis 3.1): reconstruction,
// what the prediction reproduces, vanishing moments of the lifted wavelets.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/multires/domain_transform.h"
#include "fixtures.h"

namespace deformable_gf {
namespace {

const WaveletOptions kAll[4] = {{WaveletBasis::Linear, true},
                                {WaveletBasis::Linear, false},
                                {WaveletBasis::Butterfly, true},
                                {WaveletBasis::Butterfly, false}};

std::vector<int> all_ids(int n) {
  std::vector<int> v(n);
  for (int i = 0; i < n; ++i) v[i] = i;
  return v;
}

// The nodule's free and fixed domains (the boundary of the GF model's partition).
std::vector<std::vector<int>> nodule_domains(const SubdivisionHierarchy& h) {
  const std::vector<int> fixed = nodule_fixed_vertices(h.mesh);
  std::vector<char> is_fixed(h.mesh.num_vertices(), 0);
  for (int v : fixed) is_fixed[v] = 1;
  std::vector<int> free;
  for (int v = 0; v < h.mesh.num_vertices(); ++v)
    if (!is_fixed[v]) free.push_back(v);
  auto d = split_domains(h, free);
  for (auto& x : split_domains(h, fixed)) d.push_back(x);
  return d;
}

TEST(WaveletTransform, PerfectReconstructionOnRandomData) {
  const SubdivisionHierarchy h = nodule(3);
  const Eigen::VectorXd a = vertex_areas(h.mesh);
  std::mt19937 rng(7);
  std::normal_distribution<double> N;
  for (const auto& o : kAll)
    for (const auto& dom : nodule_domains(h)) {
      const DomainTransform t(h, dom, a, o);
      Eigen::MatrixXd X(3 * t.size(), 3);
      for (Eigen::Index i = 0; i < X.size(); ++i) X.data()[i] = N(rng);
      Eigen::MatrixXd Y = X;
      t.forward(Y);
      EXPECT_GT((Y - X).norm(), 1e-3 * X.norm()) << wavelet_name(o);  // it did something
      t.inverse(Y, t.levels());
      EXPECT_LT((Y - X).cwiseAbs().maxCoeff(), 1e-12 * X.cwiseAbs().maxCoeff()) << wavelet_name(o);
    }
}

TEST(WaveletTransform, DomainsAreConnectedAndCoarseToFine) {
  const SubdivisionHierarchy h = nodule(3);
  const auto doms = nodule_domains(h);
  ASSERT_EQ(doms.size(), 2u);  // the free region and the support cap are each connected
  size_t total = 0;
  for (const auto& d : doms) {
    total += d.size();
    for (size_t i = 1; i < d.size(); ++i) {
      EXPECT_LT(d[i - 1], d[i]);
      EXPECT_LE(h.vertex_level[d[i - 1]], h.vertex_level[d[i]]);
    }
  }
  EXPECT_EQ(total, static_cast<size_t>(h.mesh.num_vertices()));
  // two separate caps of the sphere are two domains
  std::vector<int> caps;
  const double zmax = h.mesh.vertices.row(2).cwiseAbs().maxCoeff();
  for (int v = 0; v < h.mesh.num_vertices(); ++v)
    if (std::abs(h.mesh.vertices(2, v)) > 0.8 * zmax) caps.push_back(v);
  EXPECT_EQ(split_domains(h, caps).size(), 2u);
}

// Values linear over the base faces: random at level 0, the average of the parents at
// every odd vertex (the hierarchical-basis interpolant, 3.1.3).
Eigen::VectorXd coarse_linear(const SubdivisionHierarchy& h, std::mt19937& rng) {
  std::normal_distribution<double> N;
  Eigen::VectorXd f(3 * h.mesh.num_vertices());
  for (int v = 0; v < h.mesh.num_vertices(); ++v) {
    if (h.vertex_level[v] == 0) {
      for (int k = 0; k < 3; ++k) f(3 * v + k) = N(rng);
    } else {
      const auto e = h.parent_edge[v];
      f.segment<3>(3 * v) = 0.5 * (f.segment<3>(3 * e[0]) + f.segment<3>(3 * e[1]));
    }
  }
  return f;
}

TEST(WaveletTransform, UnliftedLinearHasNoDetailForCoarseLinearData) {
  const SubdivisionHierarchy h = nodule(3);
  const Eigen::VectorXd a = vertex_areas(h.mesh);
  std::mt19937 rng(3);
  const Eigen::VectorXd f = coarse_linear(h, rng);
  const DomainTransform t(h, all_ids(h.mesh.num_vertices()), a, {WaveletBasis::Linear, false});
  Eigen::VectorXd w = f;
  t.forward(w.data());
  const int nb = t.level_end(0);
  EXPECT_LT(w.tail(w.size() - 3 * nb).cwiseAbs().maxCoeff(), 1e-14 * f.cwiseAbs().maxCoeff());
  EXPECT_LT((w.head(3 * nb) - f.head(3 * nb)).cwiseAbs().maxCoeff(), 1e-15);  // interpolating: base = values
  // on the split domains, the details vanish wherever both aunts are in the domain
  for (const auto& dom : nodule_domains(h)) {
    const DomainTransform td(h, dom, a, {WaveletBasis::Linear, false});
    Eigen::VectorXd x(3 * td.size());
    for (int p = 0; p < td.size(); ++p) x.segment<3>(3 * p) = f.segment<3>(3 * dom[p]);
    td.forward(x.data());
    int interior = 0;
    for (int p = td.level_end(0); p < td.size(); ++p)
      if (td.predict_end(p) - td.predict_begin(p) == 2) {
        EXPECT_LT(x.segment<3>(3 * p).cwiseAbs().maxCoeff(), 1e-14);
        ++interior;
      }
    EXPECT_GT(interior, (td.size() - td.level_end(0)) / 3);
  }
  // while the lifted transform and the butterfly do see detail in such data
  const DomainTransform tb(h, all_ids(h.mesh.num_vertices()), a, {WaveletBasis::Butterfly, false});
  Eigen::VectorXd wb = f;
  tb.forward(wb.data());
  EXPECT_GT(wb.tail(wb.size() - 3 * nb).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(WaveletTransform, EveryPredictionReproducesConstants) {
  const SubdivisionHierarchy h = nodule(3);
  const Eigen::VectorXd a = vertex_areas(h.mesh);
  for (const auto& o : kAll)
    for (const auto& dom : nodule_domains(h)) {
      const DomainTransform t(h, dom, a, o);
      for (int p = t.level_end(0); p < t.size(); ++p) {
        double sum = 0;
        for (auto* e = t.predict_begin(p); e != t.predict_end(p); ++e) sum += e->w;
        EXPECT_NEAR(sum, 1.0, 1e-15) << wavelet_name(o) << " position " << p;
      }
    }
}

// Sum_l a_l psi_l of the wavelet of odd position p, synthesised to the finest level.
double wavelet_integral(const DomainTransform& t, const Eigen::VectorXd& a_dom, int p, double* abs_integral) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(3 * t.size());
  x(3 * p) = 1.0;
  t.inverse(x.data());
  double s = 0, sa = 0;
  for (int q = 0; q < t.size(); ++q) s += a_dom(q) * x(3 * q), sa += a_dom(q) * std::abs(x(3 * q));
  *abs_integral = sa;
  return s;
}

TEST(WaveletTransform, LiftedWaveletsHaveZeroMean) {
  const SubdivisionHierarchy h = nodule(3);
  const Eigen::VectorXd a = vertex_areas(h.mesh);
  for (const auto& o : kAll)
    for (const auto& dom : nodule_domains(h)) {
      const DomainTransform t(h, dom, a, o);
      Eigen::VectorXd ad(t.size());
      for (int q = 0; q < t.size(); ++q) ad(q) = a(dom[q]);
      double worst = 0, least_unlifted = 1e300;
      for (int p = t.level_end(0); p < t.size(); ++p) {
        if (t.lift_begin(p) == t.lift_end(p) && o.lifted) continue;  // no aunt in the domain: left unlifted (3.1.5)
        double sa = 0;
        const double s = wavelet_integral(t, ad, p, &sa);
        worst = std::max(worst, std::abs(s) / sa);
        least_unlifted = std::min(least_unlifted, std::abs(s) / sa);
      }
      if (o.lifted) EXPECT_LT(worst, 1e-12) << wavelet_name(o);
      else EXPECT_GT(least_unlifted, 0.1) << wavelet_name(o);  // unlifted wavelets are scaling functions
    }
}

// A flat torus: an N x N periodic grid of the unit square lattice, each cell split along
// the same diagonal (valence 6 everywhere, an affine image of the regular lattice),
// embedded as a torus of revolution so that it is a closed surface.
TriangleMesh flat_torus(int N) {
  TriangleMesh m;
  m.vertices.resize(3, N * N);
  auto id = [&](int i, int j) { return ((i + N) % N) * N + (j + N) % N; };
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) {
      const double u = 2 * M_PI * i / N, v = 2 * M_PI * j / N;
      m.vertices.col(id(i, j)) << (2 + std::cos(v)) * std::cos(u), (2 + std::cos(v)) * std::sin(u), std::sin(v);
    }
  m.faces.resize(3, 2 * N * N);
  int f = 0;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) {
      m.faces.col(f++) << id(i, j), id(i + 1, j), id(i + 1, j + 1);
      m.faces.col(f++) << id(i, j), id(i + 1, j + 1), id(i, j + 1);
    }
  if (!check_closed_manifold(m).empty() || enclosed_volume(m) < 0) m.faces.row(1).swap(m.faces.row(2));
  return m;
}

TEST(WaveletTransform, ButterflyReproducesCubicsOnTheRegularLattice) {
  const int N = 8;
  const TriangleMesh torus = flat_torus(N);
  ASSERT_EQ(check_closed_manifold(torus), "");
  const SubdivisionHierarchy h = loop_subdivide(torus, 2);
  // lattice coordinates (period P on each level: N, 2N, 4N in units of that level's spacing)
  const int n = h.mesh.num_vertices();
  Eigen::Matrix2Xd q(2, n);
  for (int v = 0; v < N * N; ++v) q.col(v) << v / N, v % N;
  auto wrap = [&](Eigen::Vector2d d) {
    for (int k = 0; k < 2; ++k) d(k) -= N * std::round(d(k) / N);
    return d;
  };
  for (int v = N * N; v < n; ++v) {
    const auto e = h.parent_edge[v];
    q.col(v) = q.col(e[0]) + 0.5 * wrap(q.col(e[1]) - q.col(e[0]));
  }
  const DomainTransform t(h, all_ids(n), Eigen::VectorXd::Ones(n), {WaveletBasis::Butterfly, false});
  auto cubic = [](const Eigen::Vector2d& x) {
    return 0.3 + x(0) - 2 * x(1) + 0.7 * x(0) * x(1) - 0.4 * x(1) * x(1) + 0.25 * x(0) * x(0) * x(1) -
           0.1 * x(1) * x(1) * x(1) + 0.05 * x(0) * x(0) * x(0);
  };
  int checked = 0;
  for (int p = t.level_end(0); p < n; ++p) {
    ASSERT_EQ(t.predict_end(p) - t.predict_begin(p), 8) << "position " << p;  // full butterfly stencils
    double pred = 0;
    for (auto* e = t.predict_begin(p); e != t.predict_end(p); ++e) pred += e->w * cubic(wrap(q.col(e->pos) - q.col(p)));
    EXPECT_NEAR(pred, cubic(Eigen::Vector2d::Zero()), 1e-12) << "position " << p;
    ++checked;
  }
  EXPECT_EQ(checked, n - N * N);
  // the linear prediction reproduces only linear functions
  const DomainTransform tl(h, all_ids(n), Eigen::VectorXd::Ones(n), {WaveletBasis::Linear, false});
  double lin_err = 0, quad_err = 0;
  for (int p = tl.level_end(0); p < n; ++p) {
    double pl = 0, pq = 0;
    for (auto* e = tl.predict_begin(p); e != tl.predict_end(p); ++e) {
      const Eigen::Vector2d d = wrap(q.col(e->pos) - q.col(p));
      pl += e->w * (1 + d(0) - 3 * d(1));
      pq += e->w * d(0) * d(0);
    }
    lin_err = std::max(lin_err, std::abs(pl - 1));
    quad_err = std::max(quad_err, std::abs(pq));
  }
  EXPECT_LT(lin_err, 1e-14);
  EXPECT_GT(quad_err, 0.1);
}

TEST(WaveletTransform, PartialReconstructionIsTheCoarseApproximation) {
  // Stopping the synthesis at level l gives the values the full synthesis gives when all
  // details above l are zero (level of detail, 3.3.5).
  const SubdivisionHierarchy h = nodule(3);
  const Eigen::VectorXd a = vertex_areas(h.mesh);
  std::mt19937 rng(11);
  std::normal_distribution<double> N;
  for (const auto& o : kAll) {
    const DomainTransform t(h, all_ids(h.mesh.num_vertices()), a, o);
    Eigen::VectorXd w(3 * t.size());
    for (Eigen::Index i = 0; i < w.size(); ++i) w(i) = N(rng);
    for (int l = 0; l < t.levels(); ++l) {
      Eigen::VectorXd part = w, trunc = w;
      t.inverse(part.data(), l);
      trunc.tail(trunc.size() - 3 * t.level_end(l)).setZero();
      t.inverse(trunc.data());
      const int k = 3 * t.level_end(l);
      EXPECT_LT((part.head(k) - trunc.head(k)).cwiseAbs().maxCoeff(), 1e-12) << wavelet_name(o) << " level " << l;
    }
  }
  test::expect_msg([&] {
    const DomainTransform t(h, all_ids(h.mesh.num_vertices()), a, {});
    Eigen::VectorXd w = Eigen::VectorXd::Zero(3 * t.size());
    t.inverse(w.data(), 4);
  }, "reconstruction level 4 outside [0, 3]");
}

TEST(WaveletTransform, BadInputIsRefused) {
  const SubdivisionHierarchy h = nodule(2);
  const Eigen::VectorXd a = vertex_areas(h.mesh);
  test::expect_msg([&] { DomainTransform(h, {0, 1, 1}, a, {}); }, "vertex 1 listed twice");
  test::expect_msg([&] { DomainTransform(h, {0, 9999}, a, {}); }, "vertex id 9999 outside");
  test::expect_msg([&] { DomainTransform(h, {0, 1}, Eigen::VectorXd::Ones(3), {}); }, "3 nodal areas");
  test::expect_msg([&] { parse_wavelet_basis("haar"); }, "unknown wavelet basis 'haar'");
}

}  // namespace
}  // namespace deformable_gf
