#include "deformable_gf/haptics/contact_stiffness.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <string>

#include "deformable_gf/capacitance/principal_inverse.h"
#include "deformable_gf/haptics/input_checks.h"

namespace deformable_gf {
namespace {

constexpr double kMinRcond = 1e-13;  // as PrincipalInverse: below this C is treated as singular

// Returns W^T Xi_SS^-1 (nondimensional) for the 3s x c matrix W = D_a R (R given).
// Reciprocal (FEM) models: Xi_SS = M D_a with M SPD (Maxwell-Betti), so
// W^T Xi_SS^-1 = R^T M^-1 and one Cholesky solve M X = R suffices. Otherwise LU of Xi_SS.
Eigen::MatrixXd area_weighted_inverse(const GFModel& m, const std::vector<int>& S, const Eigen::MatrixXd& R,
                                      const char* what) {
  std::vector<int> pos;
  for (int v : S) pos.push_back(m.free_index()[v]);
  const std::vector<Eigen::Index> cols = scalar_indices(pos);
  Eigen::MatrixXd xi = m.xi_pp.gather(cols, cols);
  double rcond;
  Eigen::MatrixXd X;
  if (m.reciprocal()) {
    for (size_t j = 0; j < cols.size(); ++j) xi.col(j) /= m.areas(S[j / 3]);
    const Eigen::LLT<Eigen::MatrixXd> llt(xi);
    rcond = llt.info() == Eigen::Success ? llt.rcond() : 0.0;
    if (rcond >= kMinRcond) X = llt.solve(R);
  } else {
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(xi);
    rcond = lu.rcond();
    Eigen::MatrixXd W = R;
    for (Eigen::Index r = 0; r < W.rows(); ++r) W.row(r) *= m.areas(S[r / 3]);
    if (rcond >= kMinRcond) X = lu.transpose().solve(W);
  }
  if (!(rcond >= kMinRcond))
    throw SingularCapacitanceError(std::string(what) + ": capacitance matrix of " + std::to_string(S.size()) +
                                   " contact vertices is numerically singular (rcond " + std::to_string(rcond) + ")");
  return X.transpose();
}

// Checks the patches and flattens them; patch_of[k] is the patch of flat vertex k.
std::vector<int> flatten(const GFModel& m, double G, const std::vector<std::vector<int>>& patches,
                         std::vector<int>& patch_of, const char* what) {
  haptics_checks::positive(G, what, "shear modulus [Pa]");
  if (patches.empty()) throw std::invalid_argument(std::string(what) + ": no contact patches");
  std::vector<char> used(m.num_vertices(), 0);
  std::vector<int> S;
  for (size_t i = 0; i < patches.size(); ++i) {
    if (patches[i].empty())
      throw std::invalid_argument(std::string(what) + ": contact patch " + std::to_string(i) + " is empty");
    for (int v : patches[i]) {
      haptics_checks::free_vertex(m, v, what);
      if (used[v]++)
        throw std::invalid_argument(std::string(what) + ": vertex " + std::to_string(v) +
                                    " appears more than once in the contact patches");
      S.push_back(v);
      patch_of.push_back(static_cast<int>(i));
    }
  }
  return S;
}

// 3s x 3d indicator: rows of vertex k, columns of its patch, identity block.
Eigen::MatrixXd patch_indicator(const std::vector<int>& patch_of, size_t d) {
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(3 * patch_of.size(), 3 * d);
  for (size_t k = 0; k < patch_of.size(); ++k) R.block<3, 3>(3 * k, 3 * patch_of[k]).setIdentity();
  return R;
}

}  // namespace

Eigen::MatrixXd contact_stiffness(const GFModel& model, double G, const std::vector<int>& S) {
  const char* what = "contact_stiffness";
  if (S.empty()) throw std::invalid_argument("contact_stiffness: empty contact set S");
  std::vector<int> patch_of;
  const std::vector<int> flat = flatten(model, G, {S}, patch_of, what);
  // K_S = -a_S^T C^-1 = a_S^T Xi_SS^-1 (eq. 4.11, C = -Xi_SS), scaled by G L.
  return area_weighted_inverse(model, flat, patch_indicator(patch_of, 1), what) * (G * model.length_scale_m);
}

std::vector<std::vector<Eigen::MatrixXd>> patch_stiffness_blocks(const GFModel& model, double G,
                                                                 const std::vector<std::vector<int>>& patches) {
  const char* what = "patch_stiffness_blocks";
  std::vector<int> patch_of;
  const std::vector<int> S = flatten(model, G, patches, patch_of, what);
  const size_t d = patches.size();
  // Row block i of A_i^T Xi_SS^-1, A_i = a_S restricted to patch i: forces on patch i.
  const Eigen::MatrixXd K = area_weighted_inverse(model, S, patch_indicator(patch_of, d), what) *
                            (G * model.length_scale_m);
  std::vector<std::vector<Eigen::MatrixXd>> blocks(d, std::vector<Eigen::MatrixXd>(d));
  for (size_t i = 0; i < d; ++i) {
    Eigen::Index col = 0;
    for (size_t j = 0; j < d; ++j) {
      const Eigen::Index w = 3 * static_cast<Eigen::Index>(patches[j].size());
      blocks[i][j] = K.block(3 * i, col, 3, w);
      col += w;
    }
  }
  return blocks;
}

Eigen::MatrixXd patch_translation_stiffness(const GFModel& model, double G,
                                            const std::vector<std::vector<int>>& patches) {
  const auto blocks = patch_stiffness_blocks(model, G, patches);
  const size_t d = patches.size();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(3 * d, 3 * d);
  for (size_t i = 0; i < d; ++i)
    for (size_t j = 0; j < d; ++j)
      for (size_t k = 0; k < patches[j].size(); ++k) K.block<3, 3>(3 * i, 3 * j) += blocks[i][j].middleCols<3>(3 * k);
  return K;
}

}  // namespace deformable_gf
