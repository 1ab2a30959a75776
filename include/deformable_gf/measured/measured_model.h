// A GF model estimated from probing (thesis 6.2): presses with known forces and observed
// surface displacements -> the free-surface GF block Xi_pp, column by column.
//   1. observations: vertex displacements as given, or observed points mapped to the
//      vertices (point_mapping.h);
//   2. the support: given, or detected (fixed_region.h);
//   3. per pressed vertex j and observed vertex i, the 3x3 block by robust least
//      squares over the presses at j (block_fit.h), u = Xi_ij p with p the traction
//      f / a_j (eq. 2.5);
//   4. the entries at vertices never observed in a column by Laplace's equation (6.2.2,
//      laplace_fill.h);
//   5. the columns of odd vertices that were not pressed from their parent edge (6.2.3,
//      odd_vertex_inference.h).
// The result is an ordinary GFModel (method "measured", not reciprocal: the CMA takes
// the LU path; optionally made reciprocal and definite) whose GF columns are the pressed and inferred vertices (a contactable
// subset, thesis 2.1.6), with the uncertainty of every column.
#pragma once

#include <string>
#include <vector>

#include "deformable_gf/measured/block_fit.h"
#include "deformable_gf/measured/odd_vertex_inference.h"
#include "deformable_gf/measured/point_mapping.h"
#include "deformable_gf/measured/probe_measurements.h"
#include "deformable_gf/model/gf_model.h"

namespace deformable_gf {

struct MeasuredModelOptions {
  /// The shear modulus G [Pa] the GFs are made nondimensional with (thesis 2.2.5): any
  /// positive value; the model reproduces the measured compliance when run with the same
  /// shear modulus (the node's ~shear_modulus). Required.
  double shear_modulus_pa = 0;
  double poisson_ratio = 0.4;  ///< recorded only: a measured model has no material law
  std::vector<int> fixed;      ///< the support; empty: detected with fixed_threshold_m
  double fixed_threshold_m = 0;  ///< detection: vertices never displaced beyond this [m]
  BlockFitOptions fit;
  bool laplace_fill = true;    ///< false: unobserved entries stay zero (for comparison)
  bool infer_odd = true;       ///< infer the columns of unpressed odd vertices (needs subdivision connectivity)
  OddInference odd = OddInference::Shifted;
  PointMappingOptions points;
  GFPrecision precision = GFPrecision::Float64;
  /// Impose Maxwell-Betti reciprocity and positive compliance, which a linear elastic
  /// object has and noisy, partly observed estimates lack: the compliance of the GF
  /// columns is replaced by its nearest symmetric positive definite one
  /// (symmetrise_compliance, model/model_health.h). Averaging M_ij with M_ji also halves
  /// the noise variance of the off-diagonal blocks; a haptic loop never gains energy.
  bool reciprocal = false;
  std::string source;          ///< provenance: the measurement file
};

struct MeasuredColumnReport {
  int vertex = -1;
  int presses = 0;        ///< presses at the vertex
  int rank = 0;           ///< identified load directions (3: all columns)
  int observed_rows = 0;  ///< free vertices with an estimated block
  int filled_rows = 0;    ///< free vertices filled by Laplace's equation (or left zero)
  int rejected = 0;       ///< observations given weight 0 by the robust fit, summed over rows
  double residual_rms_m = 0;  ///< RMS fit residual |u - Xi p| [m] over the observed rows
};

struct MeasuredModelReport {
  std::vector<MeasuredColumnReport> pressed;  ///< one per pressed vertex, ascending
  std::vector<int> inferred;                  ///< odd vertices inferred (6.2.3)
  std::vector<int> fixed;                     ///< the support used
  bool fixed_detected = false;
  int unreachable_rows = 0;
  int raised_eigenvalues = -1;  ///< reciprocal: eigenvalues raised to make it definite (-1: not imposed)   ///< filled rows with no observed vertex in their mesh component (set to zero)
  std::vector<std::string> warnings;          ///< e.g. presses along fewer than three directions
};

/// Estimates the model from `m` on the rest surface `rest_m` (object frame, metres;
/// closed, manifold). Throws std::invalid_argument naming the problem: invalid mesh or
/// options, a pressed vertex in the support, an empty or all-vertex support, a press
/// that observes nothing.
GFModel estimate_measured_model(const TriangleMesh& rest_m, const ProbeMeasurements& m,
                                const MeasuredModelOptions& options, MeasuredModelReport* report = nullptr);

/// The measured response as a dense 3n x 3n matrix over all vertices (rows of support
/// vertices zero; column block j empty for a vertex without columns): the layout the
/// estimation works in, also used by tests to compare with a model.
Eigen::MatrixXd all_vertex_gf(const GFModel& model);

}  // namespace deformable_gf
