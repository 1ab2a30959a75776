// A CHOLMOD (64-bit) common and factor that release themselves, a full solve read on
// some rows, and the memory sizes in their messages: shared by the Schur and forward
// column methods, which work on the supernodal factor directly.
#pragma once

#include <Eigen/CholmodSupport>

#include <stdexcept>
#include <string>
#include <vector>

namespace deformable_gf {

// "<n> MiB", for the memory-limit messages.
inline std::string mib(double bytes) { return std::to_string(static_cast<long long>(bytes / (1 << 20))) + " MiB"; }

// Released even when a constructor throws (members are).
struct CholmodCommon {
  cholmod_common c;
  CholmodCommon() {
    cholmod_l_start(&c);
    c.print = 0;  // abandoned orderings print "out of memory" (see ColumnSolves)
  }
  ~CholmodCommon() { cholmod_l_finish(&c); }
  CholmodCommon(const CholmodCommon&) = delete;
  CholmodCommon& operator=(const CholmodCommon&) = delete;
};

struct CholmodFactor {
  cholmod_factor* L = nullptr;
  cholmod_common* c;
  explicit CholmodFactor(cholmod_common* common) : c(common) {}
  ~CholmodFactor() {
    if (L) cholmod_l_free_factor(&L, c);
  }
  CholmodFactor(const CholmodFactor&) = delete;
  CholmodFactor& operator=(const CholmodFactor&) = delete;
};

// (K^-1 F)(rows, :) by CHOLMOD's solve with the factor of K; `who` names the method in
// the error.
inline Eigen::MatrixXd cholmod_solve_rows(cholmod_factor* L, cholmod_common* c, const Eigen::MatrixXd& F,
                                          const std::vector<Eigen::Index>& rows, const char* who) {
  Eigen::MatrixXd B = F;
  cholmod_dense b = Eigen::viewAsCholmod(B);
  cholmod_dense* X = cholmod_l_solve(CHOLMOD_A, L, &b, c);
  if (!X) throw std::runtime_error(std::string(who) + ": CHOLMOD solve failed (status " + std::to_string(c->status) + ")");
  const Eigen::Map<const Eigen::MatrixXd> U(static_cast<const double*>(X->x), F.rows(), F.cols());
  Eigen::MatrixXd out = U(rows, Eigen::all);
  cholmod_l_free_dense(&X, c);
  return out;
}

}  // namespace deformable_gf
