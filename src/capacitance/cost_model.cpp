#include "deformable_gf/capacitance/cost_model.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <fstream>
#include <functional>
#include <random>
#include <stdexcept>
#include <vector>

#include "deformable_gf/capacitance/principal_inverse.h"

namespace deformable_gf {
namespace {

double best_of(int reps, const std::function<void()>& f) {
  double best = 1e30;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

// Non-negative least squares in relative error, by trying every subset of the (three)
// monomials and keeping the best fit whose coefficients are all >= 0.
Eigen::VectorXd fit(const Eigen::MatrixXd& A, const Eigen::VectorXd& t) {
  Eigen::MatrixXd W = A;
  for (Eigen::Index i = 0; i < t.size(); ++i) W.row(i) /= t(i);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(t.size());
  const int k = static_cast<int>(A.cols());
  Eigen::VectorXd best = Eigen::VectorXd::Zero(k);
  double best_err = 1e300;
  for (int mask = 1; mask < (1 << k); ++mask) {
    std::vector<int> cols;
    for (int j = 0; j < k; ++j) if (mask & (1 << j)) cols.push_back(j);
    Eigen::MatrixXd Ws(W.rows(), cols.size());
    for (size_t j = 0; j < cols.size(); ++j) Ws.col(j) = W.col(cols[j]);
    const Eigen::VectorXd c = Ws.colPivHouseholderQr().solve(b);
    if ((c.array() < 0).any()) continue;
    const double err = (Ws * c - b).squaredNorm();
    if (err < best_err) {
      best_err = err;
      best.setZero();
      for (size_t j = 0; j < cols.size(); ++j) best(cols[j]) = c(j);
    }
  }
  return best;
}

}  // namespace

CostModel CostModel::calibrate(bool spd, int max_size) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  const int N = max_size + 30;
  Eigen::MatrixXd A(N, N);
  for (Eigen::Index i = 0; i < A.size(); ++i) A.data()[i] = g(rng);
  const Eigen::MatrixXd M = spd ? Eigen::MatrixXd(A * A.transpose() / N + Eigen::MatrixXd::Identity(N, N))
                                : Eigen::MatrixXd(A / std::sqrt(double(N)) + 3 * Eigen::MatrixXd::Identity(N, N));
  PrincipalInverse::Options opt;
  opt.symmetric_positive_definite = spd;
  opt.drift_tolerance = 1e300;  // time the update alone
  auto lookup = [&M](const std::vector<Eigen::Index>& r, const std::vector<Eigen::Index>& c) {
    return Eigen::MatrixXd(M(r, c));
  };
  std::vector<double> sizes;
  for (int n = 12; n <= max_size; n = n * 3 / 2) sizes.push_back(n);
  sizes.push_back(max_size);
  std::vector<Eigen::Vector3d> ref_rows;
  std::vector<double> ref_t;
  std::vector<Eigen::Vector3d> upd_rows;
  std::vector<double> upd_t;
  for (double nd : sizes) {
    const int n = static_cast<int>(nd);
    std::vector<Eigen::Index> I(n);
    for (int i = 0; i < n; ++i) I[i] = i;
    PrincipalInverse inv(lookup, opt);
    ref_t.push_back(best_of(3, [&] { inv.reset(I); }));
    ref_rows.push_back(Eigen::Vector3d(nd * nd * nd, nd * nd, 1));
    for (int delta : {3, 12}) {
      std::vector<Eigen::Index> add(delta), rem(I.begin(), I.begin() + std::min(delta, n - 1));
      for (int d = 0; d < delta; ++d) add[d] = n + d;
      const double k = n - static_cast<double>(rem.size()), a = delta, r = static_cast<double>(rem.size());
      double t = 1e30;
      for (int rep = 0; rep < 3; ++rep) {
        inv.reset(I);
        const auto t0 = std::chrono::steady_clock::now();
        inv.update(add, rem);
        t = std::min(t, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
      upd_t.push_back(std::max(t, 1e-9));
      upd_rows.push_back(Eigen::Vector3d(k * k * (a + r) + k * (a * a + r * r), a * a * a + r * r * r, 1));
    }
  }
  CostModel cm;
  Eigen::MatrixXd Ar(ref_rows.size(), 3), Au(upd_rows.size(), 3);
  for (size_t i = 0; i < ref_rows.size(); ++i) Ar.row(i) = ref_rows[i];
  for (size_t i = 0; i < upd_rows.size(); ++i) Au.row(i) = upd_rows[i];
  const Eigen::VectorXd cr = fit(Ar, Eigen::Map<Eigen::VectorXd>(ref_t.data(), ref_t.size()));
  const Eigen::VectorXd cu = fit(Au, Eigen::Map<Eigen::VectorXd>(upd_t.data(), upd_t.size()));
  cm.c3 = cr(0);
  cm.c2 = cr(1);
  cm.c0 = cr(2);
  cm.d1 = cu(0);
  cm.d3 = cu(1);
  cm.d0 = cu(2);
  cm.calibrated = true;
  return cm;
}

void CostModel::save(const std::string& path, bool spd) const {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write cost model '" + path + "'");
  out.precision(17);
  out << "deformable_gf-cost-model 2 " << (spd ? "spd" : "general") << " " << c3 << " " << c2 << " " << c0 << " "
      << d1 << " " << d3 << " " << d0 << "\n";
}

CostModel CostModel::load(const std::string& path, bool spd) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read cost model '" + path + "'");
  std::string tag, kind;
  int version = 0;
  CostModel cm;
  if (!(in >> tag >> version >> kind >> cm.c3 >> cm.c2 >> cm.c0 >> cm.d1 >> cm.d3 >> cm.d0) ||
      tag != "deformable_gf-cost-model")
    throw std::runtime_error("cost model file '" + path + "' is malformed");
  // Version 2 times the in-place update; a version 1 file measured an older, slower one.
  if (version != 2)
    throw std::runtime_error("cost model file '" + path + "' was calibrated for another update (version " +
                             std::to_string(version) + ", expected 2)");
  if (kind != (spd ? "spd" : "general"))
    throw std::runtime_error("cost model file '" + path + "' is for " + kind + " matrices");
  cm.calibrated = true;
  return cm;
}

}  // namespace deformable_gf
