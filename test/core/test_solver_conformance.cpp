// One conformance suite for every solver of the one interface (CapacitanceSolver over
// dense FEM GFs, over decompressed wavelet GFs, FastSummationSolver over a wavelet-only
// model, and a coarse level of HierarchicalSolver): on a random walk of contact sets
// (whole-vertex and normal-only constraints, added and removed a few at a time, with the
// inverse cache on and off), each sequentially updated solve equals a fresh solver's and
// a direct dense solve of the same boundary-value problem built from the GF matrix the
// implementation stands for; deformation, selective deformation, support tractions and
// contact stiffness agree with that matrix too.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <functional>
#include <random>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/multires/fast_summation_solver.h"
#include "deformable_gf/multires/hierarchical_gf.h"
#include "deformable_gf/multires/hierarchical_solver.h"
#include "deformable_gf/multires/solver_factory.h"
#include "deformable_gf/multires/wavelet_gf.h"
#include "fixtures.h"

namespace deformable_gf {
namespace {

constexpr double kG = 1e4;

struct Implementation {
  std::string name;
  std::function<std::unique_ptr<CapacitanceSolver>()> make;
  Eigen::MatrixXd xi_pp, xi_up;  // the GFs it stands for (nondimensional)
  std::vector<int> allowed;      // vertices it may constrain
};

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-300);
}

struct Direct {
  Eigen::Matrix3Xd tractions;  // [Pa], S then S_normal
  Eigen::VectorXd loads;       // nondimensional, on the free columns (3|free|)
};

// The mixed BVP solved from scratch: unknown tractions at S (3 each) and lambda n at S_normal,
// displacements prescribed there (whole, or along n), tractions pT at T.
Direct direct_solve(const GFModel& m, const Eigen::MatrixXd& xi, const std::vector<int>& S, const std::vector<int>& Sn,
                    const Eigen::Matrix3Xd& normals, const Eigen::Matrix3Xd& u, const Eigen::VectorXd& un,
                    const std::vector<int>& T, const Eigen::Matrix3Xd& pT) {
  const double L = m.length_scale_m;
  const Eigen::Index s = S.size(), q = Sn.size(), nc = 3 * s + q;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3 * m.free.size(), nc);  // unknowns -> free-column loads
  for (Eigen::Index i = 0; i < s; ++i)
    for (int a = 0; a < 3; ++a) B(3 * m.free_index()[S[i]] + a, 3 * i + a) = 1;
  Eigen::Matrix3Xd n(3, q);
  for (Eigen::Index k = 0; k < q; ++k) {
    n.col(k) = normals.col(k).normalized();
    B.block<3, 1>(3 * m.free_index()[Sn[k]], 3 * s + k) = n.col(k);
  }
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(nc, 3 * m.free.size());  // free displacements -> prescribed values
  for (Eigen::Index i = 0; i < s; ++i)
    for (int a = 0; a < 3; ++a) R(3 * i + a, 3 * m.free_index()[S[i]] + a) = 1;
  for (Eigen::Index k = 0; k < q; ++k) R.block<1, 3>(3 * s + k, 3 * m.free_index()[Sn[k]]) = n.col(k).transpose();
  Eigen::VectorXd pt = Eigen::VectorXd::Zero(3 * m.free.size());
  for (size_t j = 0; j < T.size(); ++j) pt.segment<3>(3 * m.free_index()[T[j]]) = pT.col(j) / kG;
  Eigen::VectorXd target(nc);
  for (Eigen::Index i = 0; i < s; ++i) target.segment<3>(3 * i) = u.col(i) / L;
  target.tail(q) = un / L;
  const Eigen::VectorXd x = (R * xi * B).fullPivLu().solve(target - R * xi * pt);
  Direct d;
  d.loads = B * x + pt;
  d.tractions.resize(3, s + q);
  for (Eigen::Index i = 0; i < s; ++i) d.tractions.col(i) = x.segment<3>(3 * i) * kG;
  for (Eigen::Index k = 0; k < q; ++k) d.tractions.col(s + k) = x(3 * s + k) * n.col(k) * kG;
  return d;
}

void random_walk(const Implementation& impl, bool cache) {
  SCOPED_TRACE(impl.name + (cache ? ", cache on" : ", cache off"));
  auto solver = impl.make();
  if (!cache) solver->set_inverse_cache(0);
  const GFModel& m = solver->model();
  std::mt19937 rng(7);
  std::vector<int> pool = impl.allowed;
  std::shuffle(pool.begin(), pool.end(), rng);
  pool.resize(std::min<size_t>(pool.size(), 24));
  std::vector<int> in;  // vertices in contact; the first third of the pool is normal-only
  const std::vector<int> T = {pool.back()};
  const Eigen::Matrix3Xd pT = Eigen::Matrix3Xd::Constant(3, 1, -40.0);
  for (int step = 0; step < 14; ++step) {
    // add or remove 1-3 vertices (never T), keeping at least one in contact
    const int k = 1 + static_cast<int>(rng() % 3);
    for (int j = 0; j < k; ++j) {
      const bool add = in.size() < 2 || (in.size() < pool.size() - 1 && rng() % 3 != 0);
      if (add) {
        for (int v : pool)
          if (v != T[0] && std::find(in.begin(), in.end(), v) == in.end()) {
            in.push_back(v);
            break;
          }
      } else {
        in.erase(in.begin() + rng() % in.size());
      }
    }
    std::vector<int> S, Sn;
    for (int v : in) (std::find(pool.begin(), pool.begin() + 8, v) != pool.begin() + 8 ? Sn : S).push_back(v);
    Eigen::Matrix3Xd normals(3, Sn.size()), u(3, S.size());
    for (size_t i = 0; i < Sn.size(); ++i) normals.col(i) = m.mesh.vertices.col(Sn[i]).normalized() + Eigen::Vector3d(0, 0, 1);
    for (size_t i = 0; i < S.size(); ++i) u.col(i) << 1e-5 * (i % 3), -2e-5 * (i % 2), -4e-4;
    const Eigen::VectorXd un = Eigen::VectorXd::Constant(Sn.size(), -3e-4);

    solver->set_constraints(S, Sn, normals);
    const ContactSolution sol = solver->solve(u, un, T, pT);
    auto fresh = impl.make();
    fresh->set_constraints(S, Sn, normals);
    const ContactSolution ref = fresh->solve(u, un, T, pT);
    const Direct d = direct_solve(m, impl.xi_pp, S, Sn, normals, u, un, T, pT);
    SCOPED_TRACE("step " + std::to_string(step) + ", " + std::to_string(S.size()) + " whole + " +
                 std::to_string(Sn.size()) + " normal");
    EXPECT_LT(rel(sol.tractions, ref.tractions), 1e-9);
    EXPECT_LT(rel(sol.tractions, d.tractions), 1e-8);

    // deformation: every vertex, and selectively, against the matrix it stands for
    const Eigen::VectorXd u_free = impl.xi_pp * d.loads * m.length_scale_m;
    const Eigen::Matrix3Xd full = solver->displacements(sol);
    Eigen::Matrix3Xd expect = Eigen::Matrix3Xd::Zero(3, m.num_vertices());
    for (size_t i = 0; i < m.free.size(); ++i) expect.col(m.free[i]) = u_free.segment<3>(3 * i);
    EXPECT_LT(rel(full, expect), 1e-8);
    const std::vector<int> D = {S.empty() ? Sn[0] : S[0], T[0], m.fixed[0], pool[3]};
    const Eigen::Matrix3Xd part = solver->displacements(sol, D);
    for (size_t i = 0; i < D.size(); ++i) EXPECT_LT((part.col(i) - full.col(D[i])).norm(), 1e-9 * full.cwiseAbs().maxCoeff());

    // support reactions from Xi_up, and the contact stiffness K [u; u_n] = force without T
    const Eigen::VectorXd up = impl.xi_up * d.loads * kG;
    EXPECT_LT(rel(solver->support_tractions(sol), Eigen::Map<const Eigen::Matrix3Xd>(up.data(), 3, m.fixed.size())), 1e-8);
    Eigen::VectorXd stacked(u.size() + un.size());
    stacked << Eigen::Map<const Eigen::VectorXd>(u.data(), u.size()), un;
    const ContactSolution no_t = solver->solve(u, un, {}, Eigen::Matrix3Xd(3, 0));
    EXPECT_LT((solver->contact_stiffness() * stacked - no_t.force).norm(), 1e-8 * no_t.force.norm());
  }
}

const std::vector<Implementation>& implementations() {
  static const std::vector<Implementation> all = [] {
    std::vector<Implementation> v;
    const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
    const SubdivisionHierarchy h = nodule(3);
    std::vector<int> top = test::top_vertices(*f.model, 60);
    // dense FEM GFs: the SPD path
    v.push_back({"dense FEM", [m = f.model] { return std::make_unique<CapacitanceSolver>(m, kG); },
                 f.model->xi_pp.to_double(), f.model->xi_up.to_double(), top});
    // wavelet GFs, decompressed (dense, LU) and wavelet-only (fast summation, no dense Xi)
    CompressOptions o;
    o.epsilon = 0.05;
    const std::shared_ptr<const WaveletGF> w = compress_gf(*f.model, h, o);
    auto decompressed = std::make_shared<const GFModel>(with_wavelet_gf(*f.model, h, w));
    auto wavelet_only = std::make_shared<const GFModel>(attach_wavelet_gf(*f.model, h, w));
    v.push_back({"dense, decompressed wavelet GFs", [decompressed] { return std::make_unique<CapacitanceSolver>(decompressed, kG); },
                 decompressed->xi_pp.to_double(), decompressed->xi_up.to_double(), top});
    v.push_back({"fast summation, wavelet-only model", [wavelet_only] { return make_solver(wavelet_only, kG); },
                 decompressed->xi_pp.to_double(), decompressed->xi_up.to_double(), top});
    // a coarse level of the hierarchical solver: hierarchical GF columns of level 2
    auto hs = std::make_shared<HierarchicalSolver>(f.model, std::make_shared<const HierarchicalBasis>(h), kG);
    auto level = hs->model(2);
    const std::vector<char> mask = hs->level_mask(2);
    std::vector<int> allowed;
    for (int t : test::top_vertices(*f.model, 200))
      if (mask[t]) allowed.push_back(t);
    v.push_back({"hierarchical level 2", [level] { return std::make_unique<CapacitanceSolver>(level, kG); },
                 level->xi_pp.to_double(), level->xi_up.to_double(), allowed});
    return v;
  }();
  return all;
}

TEST(SolverConformance, RandomContactWalksEqualFreshAndDirectSolves) {
  for (const Implementation& impl : implementations()) {
    ASSERT_GE(impl.allowed.size(), 12u) << impl.name;
    random_walk(impl, true);
    random_walk(impl, false);
  }
}

TEST(SolverConformance, MakeSolverPicksFastSummationForWaveletOnlyModels) {
  const auto& all = implementations();
  auto fast = all[2].make();
  EXPECT_NE(dynamic_cast<FastSummationSolver*>(fast.get()), nullptr);
  EXPECT_FALSE(fast->symmetric_path());  // thresholded GFs are not reciprocal
  EXPECT_TRUE(all[0].make()->symmetric_path());
  EXPECT_EQ(dynamic_cast<FastSummationSolver*>(all[1].make().get()), nullptr);
  // the dense solver refuses a model whose GFs are only in wavelet form, and says what to use
  const GFModel& wo = fast->model();
  EXPECT_EQ(wo.xi_pp.cols(), 0);
  try {
    CapacitanceSolver dense(fast->model_ptr(), kG);
    ADD_FAILURE() << "a wavelet-only model was accepted by the dense solver";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("make_solver"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace deformable_gf
