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

struct DefiniteCompression {
  /// false: not measured (the contactable set is above eigen_limit scalars, or the
  /// uncompressed model is itself indefinite: a repair would hide its error); `why` says which
  bool checked = false;
  std::string why;
  double input_min = 0;      ///< smallest eigenvalue of D^-1/2 sym(M0) D^-1/2 (uncompressed)
  double compressed_min = 0; ///< the same for the compressed compliance, before the shift
  double shift = 0;          ///< delta (0: already definite enough)
  double after_min = 0;      ///< after the shift (measured again)
};

/// Measures the compressed compliance of `w` (wavelet GFs of `dense`, on its
/// contactable set) and, if the uncompressed model is definite and the compressed one's
/// scaled smallest eigenvalue is below target = min(input's, relative_target), adds
/// delta = target - that eigenvalue as described above to w.pp (new wavelet
/// coefficients where the transform of a point load has them). Exact eigenvalues
/// (LAPACK) for sets up to eigen_limit scalars; larger sets are not checked.
DefiniteCompression keep_compression_definite(const GFModel& dense, const SubdivisionHierarchy& h, WaveletGF& w,
                                              double relative_target = 1e-3, Eigen::Index eigen_limit = 3000);

}  // namespace deformable_gf
