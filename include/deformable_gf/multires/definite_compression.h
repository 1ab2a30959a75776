// Compression that keeps a definite compliance definite. Thresholding wavelet
// coefficients (3.49-3.51) perturbs the compliance M = Xi_SS D_a^-1 by about eps of its
// norm, and an ill-conditioned model (a measured one, a fine mesh: smallest eigenvalue
// of the symmetric part 1e-4 of the largest or less) becomes indefinite: some contact
// would do negative work, a haptic loop would gain energy, and the node refuses it.
// The repair softens every contactable vertex by the same fraction delta of its own
// compliance: M + delta diag(M0) (M0 the uncompressed compliance), i.e. delta times the
// diagonal of its own 3x3 block added to every GF column. With D = diag(M0), the
// eigenvalues of D^-1/2 sym(M) D^-1/2 rise by exactly delta, so delta is chosen from
// the smallest of them; each column changes by about delta of its peak, a vertex near
// the support no more than one far from it (a uniform shift would change a stiff
// vertex's column by a large fraction).
#pragma once

#include <string>

#include "deformable_gf/multires/wavelet_gf.h"

namespace deformable_gf {

/// How a compression made indefinite is repaired.
enum class DefiniteRepair {
  /// each contactable scalar softened by its own fraction e_j of its own compliance, e
  /// lifting each eigenvector below the target where it lives: zero where no low mode
  /// reaches, so a vertex far from the defect keeps its compressed GFs; above the
  /// eigenvalue limit it may run out of certificates where the low modes are wide
  Local,
  /// every contactable vertex softened by the same fraction delta (the smallest
  /// eigenvalue's shortfall): exact for a defect spread over the whole set; the default,
  /// because it always reaches a certificate within its attempts
  Uniform,
};

struct DefiniteCompression {
  /// false: not measured (the contactable set is above certificate_limit scalars, or the
  /// uncompressed model is itself indefinite: a repair would hide its error); `why` says which
  bool checked = false;
  std::string why;
  /// How the smallest eigenvalues below were found: exact (LAPACK dsyevr, sets up to
  /// eigen_limit scalars) or estimated by Lanczos (Spectra, larger sets). A Lanczos
  /// estimate is a Ritz value, never below the true eigenvalue.
  enum class Method { Exact, Lanczos };
  Method method = Method::Exact;
  Eigen::Index size = 0;     ///< scalars of the contactable set
  double input_min = 0;      ///< smallest eigenvalue of D^-1/2 sym(M0) D^-1/2 (uncompressed)
  /// the same for the compressed compliance, before the shift (Local above the eigenvalue
  /// limit: the smallest eigenvalue of its two-ring patches, an upper bound by interlacing)
  double compressed_min = 0;
  double shift = 0;          ///< delta (0: already definite enough); Local: the largest e_j
  /// Local only: e per contactable scalar (column_positions order, 3 per vertex) and
  /// how many are above zero
  Eigen::VectorXd softening;
  Eigen::Index softened_scalars = 0;
  int rounds = 0;  ///< Local: whole-set eigen-searches (each lifts every pair found below the target)
  int patch_lifts = 0;  ///< Local, above the eigenvalue limit: eigenpairs lifted on two-ring patches
  /// after the shift, measured again (Lanczos: on the inverse, through the certificate's factor)
  double after_min = 0;
  // Lanczos only
  Eigen::Index products = 0;   ///< products with the block or its inverse, all estimates
  bool converged = true;       ///< every estimate converged (else: the last Ritz values)
  int cholesky_attempts = 0;   ///< Cholesky factorisations of repaired blocks (one certified)
  double certificate_seconds = 0;  ///< their time
  double input_seconds = 0;        ///< of the input's factorisation
};

/// "exact eigenvalues" or "Lanczos estimate".
const char* method_name(DefiniteCompression::Method m);

/// Measures the compressed compliance of `w` (wavelet GFs of `dense`, on its
/// contactable set) and, if the uncompressed model is definite and the compressed one's
/// scaled smallest eigenvalue is below target = min(input's, relative_target), adds
/// delta = target - that eigenvalue as described above to w.pp (new wavelet
/// coefficients where the transform of a point load has them).
///
/// Sets up to eigen_limit scalars: exact eigenvalues (LAPACK), before and after.
/// Larger sets, up to certificate_limit scalars (the scaled block is formed dense in
/// double, 8 (3s)^2 bytes, decompressed 64 vertices at a time; LAPACK's 32-bit indices
/// bound it too): the input is factorised by Cholesky (LAPACK dpotrf: definite, or not
/// repaired) and its smallest eigenvalue found by Lanczos on the inverse (Spectra); the
/// compressed one's is estimated by Lanczos (a few hundred products; a Ritz value, never
/// below it), which chooses delta; a Cholesky factorisation of the repaired block's
/// scaled symmetric part certifies it positive definite, and Lanczos on its inverse
/// measures after_min. If the factorisation fails, delta is raised to 2 delta + target
/// and the repair redone from the thresholded coefficients; a certified retry that
/// overshot (after_min > 2 target) is tightened to the measured need if that certifies
/// too. At most max_attempts repaired factorisations; then std::runtime_error (w.pp is
/// left as thresholded). Above certificate_limit: not checked.
DefiniteCompression keep_compression_definite(const GFModel& dense, const SubdivisionHierarchy& h, WaveletGF& w,
                                              double relative_target = 1e-3, Eigen::Index eigen_limit = 3000,
                                              Eigen::Index certificate_limit = 32768, int max_attempts = 4,
                                              DefiniteRepair repair = DefiniteRepair::Uniform);

}  // namespace deformable_gf
