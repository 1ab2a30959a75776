// Lifted and unlifted vertex wavelets (linear and butterfly) on one surface domain of a
// subdivision-connectivity mesh, and their in-place fast wavelet transforms on 3-vector
// blocks (thesis 3.1.2-3.1.5, eqs. 3.21-3.39).
//
// A domain D is a set of vertices in its natural coarse-to-fine order (3.2.1): with the
// nested ids of SubdivisionHierarchy, sorting by id is that order, so position p of the
// domain holds its p-th smallest vertex id and the level-l vertices of D are the
// positions [0, level_end(l)). The odd vertices M(j) of level j+1 are predicted from
// level-j vertices of the same domain (AnalysisI, 3.27) and, when lifted, update their
// two aunts so that every primal wavelet has a vanishing moment (AnalysisII, 3.31-3.35).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "deformable_gf/mesh/loop_subdivision.h"

namespace deformable_gf {

enum class WaveletBasis { Linear, Butterfly };

struct WaveletOptions {
  WaveletBasis basis = WaveletBasis::Linear;
  bool lifted = true;  ///< one lifting step (3.30-3.36); false: the interpolating transform (3.26-3.29)
};

/// "lifted linear", "unlifted butterfly", ...
std::string wavelet_name(const WaveletOptions& o);
/// "linear" or "butterfly"; throws std::invalid_argument naming the value otherwise.
WaveletBasis parse_wavelet_basis(const std::string& name);

/// One stencil entry: a domain position and its weight.
struct StencilEntry {
  int pos;
  double w;
};

class DomainTransform {
 public:
  /// `vertices`: the domain's vertex ids (any order; sorted here); `areas`: nodal areas
  /// a_l of every mesh vertex (the finest-level scaling-function integrals I_L,l, 3.32).
  /// Prediction near the domain boundary follows 3.1.5: a butterfly stencil leaving the
  /// domain falls back to linear; one aunt in the domain predicts by its value; none by
  /// the nearest domain vertex of the aunts' level; lifting uses the aunts in the domain
  /// (3.33 with two, 3.39 with one) and none leaves the wavelet unlifted. Throws
  /// std::invalid_argument for ids outside the hierarchy or repeated ids.
  DomainTransform(const SubdivisionHierarchy& h, std::vector<int> vertices, const Eigen::VectorXd& areas,
                  const WaveletOptions& options);

  int size() const { return static_cast<int>(vertices_.size()); }
  int levels() const { return static_cast<int>(level_end_.size()) - 1; }  ///< L of the hierarchy
  const std::vector<int>& vertices() const { return vertices_; }
  const WaveletOptions& options() const { return options_; }
  int level(int pos) const { return level_[pos]; }
  /// Positions [0, level_end(l)) are the domain's vertices of level <= l.
  int level_end(int l) const { return level_end_[l]; }

  /// In place on x[3p..3p+2] for every position p (3 size() doubles): finest-level values
  /// to base-level scaling coefficients and wavelet coefficients (3.11).
  void forward(double* x) const;
  /// Inverse (synthesis, 3.28-3.29, 3.36) from the base level up to level `to_level`:
  /// positions [0, level_end(to_level)) then hold the level-to_level scaling coefficients
  /// (the finest values when to_level = levels(); a coarser approximation otherwise) and the
  /// finer positions keep their wavelet coefficients.
  void inverse(double* x, int to_level) const;
  void inverse(double* x) const { inverse(x, levels()); }
  /// Column by column on a 3 size() x c matrix.
  void forward(Eigen::Ref<Eigen::MatrixXd> X) const;
  void inverse(Eigen::Ref<Eigen::MatrixXd> X, int to_level) const;

  /// Prediction stencil ~s of odd position p (empty for base-level positions).
  const StencilEntry* predict_begin(int p) const { return pred_.data() + pred_ptr_[p]; }
  const StencilEntry* predict_end(int p) const { return pred_.data() + pred_ptr_[p + 1]; }
  /// Lifting coefficients s of odd position p (its aunts; empty when unlifted).
  const StencilEntry* lift_begin(int p) const { return lift_.data() + lift_ptr_[p]; }
  const StencilEntry* lift_end(int p) const { return lift_.data() + lift_ptr_[p + 1]; }
  /// Odd positions of level j+1 whose lifting updates position k (< level_end(j)), with s.
  const StencilEntry* lifted_by_begin(int j, int k) const { return rlift_.data() + rlift_ptr_[rl_off_[j] + k]; }
  const StencilEntry* lifted_by_end(int j, int k) const { return rlift_.data() + rlift_ptr_[rl_off_[j] + k + 1]; }

  /// Scaling-function integrals I_{level(p),p} (3.34) as used by the lifting.
  const Eigen::VectorXd& base_integrals() const { return integrals_; }

 private:
  std::vector<int> vertices_, level_, level_end_;
  WaveletOptions options_;
  std::vector<int> pred_ptr_, lift_ptr_;
  std::vector<StencilEntry> pred_, lift_;
  std::vector<int> rl_off_, rlift_ptr_;
  std::vector<StencilEntry> rlift_;
  Eigen::VectorXd integrals_;
};

/// Splits a vertex set into domains the transform can treat as one: its connected
/// pieces along the finest-level edges (the transform cannot exploit coherence between
/// disconnected pieces, 3.2.1). Each domain is sorted (coarse-to-fine); the domains are
/// ordered by their smallest id.
std::vector<std::vector<int>> split_domains(const SubdivisionHierarchy& h, const std::vector<int>& vertices);

}  // namespace deformable_gf
