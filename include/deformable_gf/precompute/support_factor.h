// FEM solves of contact frames with the support's stiffness factored once: the way a
// competent FEM user computes "support held, contact vertices S displaced by u_S"
// frame after frame (the peer baseline of bench_fem_baseline, without GFs).
//
// K_00, the stiffness over every DOF not held by the support, is factored once
// (CHOLMOD supernodal LLT). A frame's constraint E^T u = u_S on the 3s DOFs of S is
// imposed by Lagrange multipliers: K_00 u = E lambda, so u = X lambda with
// X = K_00^-1 E (3s solves against the kept factor) and lambda from the Schur complement
// of the contact DOFs, (E^T X) lambda = u_S (dense 3s x 3s SPD). lambda is the nodal
// force at S, i.e. the reaction of a direct solve with S prescribed. With column reuse,
// solved columns of X are kept, keyed by DOF, and a frame solves only the DOFs it has not
// seen (the FEM counterpart of precomputed GF columns, computed lazily).
#pragma once

#include <Eigen/Core>
#include <Eigen/Sparse>
#include <memory>
#include <vector>

namespace deformable_gf {

class SupportFactor {
 public:
  /// `K`: 3N x 3N stiffness (node i has DOFs 3i..3i+2); `support`: nodes held at zero;
  /// displacements are recovered for the nodes [0, recovered_nodes) (the surface
  /// vertices, which a TetMesh lists first), and only those may be constrained.
  /// Throws std::invalid_argument for a bad size or node, std::runtime_error if K_00 is
  /// not positive definite (the support does not prevent rigid motion).
  SupportFactor(const Eigen::SparseMatrix<double>& K, const std::vector<int>& support, int recovered_nodes);
  ~SupportFactor();
  SupportFactor(const SupportFactor&) = delete;
  SupportFactor& operator=(const SupportFactor&) = delete;

  struct Frame {
    Eigen::Matrix3Xd u;          ///< displacements of the nodes [0, recovered_nodes), units of K's
    Eigen::Matrix3Xd reactions;  ///< nodal forces (K u) at S (3 x s), column i for S[i]
    int solved_columns = 0;      ///< right-hand sides solved against the factor for this frame
  };

  /// Nodes S (unique, not in the support, below recovered_nodes) displaced by uS
  /// (3 x |S|), no other loads. With `reuse_columns`, columns solved in earlier calls
  /// are reused and the new ones kept. Throws std::invalid_argument naming a bad node or size.
  Frame solve(const std::vector<int>& S, const Eigen::Matrix3Xd& uS, bool reuse_columns);

  size_t kept_columns() const;        ///< columns of X kept for reuse
  size_t kept_bytes() const;          ///< their memory
  void clear_kept_columns();
  Eigen::Index free_dofs() const;     ///< size of K_00

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace deformable_gf
