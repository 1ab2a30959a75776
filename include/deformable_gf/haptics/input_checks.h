// Argument checks shared by the haptics functions: each throws std::invalid_argument
// with a message that starts with `what` and names the bad input.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "deformable_gf/model/gf_model.h"

namespace deformable_gf::haptics_checks {

/// A positive finite number (shear modulus, radius, stiffness).
inline void positive(double value, const char* what, const char* name) {
  if (!(std::isfinite(value) && value > 0))
    throw std::invalid_argument(std::string(what) + ": " + name + " must be a positive finite number, got " +
                                std::to_string(value));
}

inline void vertex_in_range(const GFModel& m, int v, const char* what) {
  if (v < 0 || v >= m.num_vertices())
    throw std::invalid_argument(std::string(what) + ": vertex id " + std::to_string(v) + " is out of range [0, " +
                                std::to_string(m.num_vertices()) + ")");
}

/// In range, not held by the support (Lambda_p^0), and with dense GF blocks: a row of
/// Xi_pp (every free vertex has one, also where it has no column of its own, as on a
/// coarse constraint level).
inline void free_row(const GFModel& m, int v, const char* what) {
  vertex_in_range(m, v, what);
  if (m.free_index()[v] < 0)
    throw std::invalid_argument(std::string(what) + ": vertex " + std::to_string(v) +
                                " is fixed by the support (free vertices only)");
  if (m.xi_pp.cols() == 0)
    throw std::invalid_argument(std::string(what) +
                                ": the model holds its GFs in wavelet form only; load it decompressed "
                                "(LoadOptions::decompress) for the haptic models");
}

/// free_row, and with GF columns.
inline void free_vertex(const GFModel& m, int v, const char* what) {
  free_row(m, v, what);
  if (!m.column_mask()[v])
    throw std::invalid_argument(std::string(what) + ": vertex " + std::to_string(v) +
                                " has no GF column (outside the model's contactable subset)");
}

}  // namespace deformable_gf::haptics_checks
