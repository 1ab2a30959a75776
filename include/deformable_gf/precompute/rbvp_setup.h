// Input checks and model scaffolding shared by the FEM and BEM precomputes: both
// build the same reference BVP (thesis 2.1.5) on the same nondimensional surface.
#pragma once

#include <string>
#include <vector>

#include "deformable_gf/model/gf_model.h"

namespace deformable_gf {

/// Sorted, deduplicated fixed set. Throws std::invalid_argument if it is empty (thesis
/// 2.1.3: at least one displacement constraint), holds an id outside [0, n), or is
/// every vertex.
std::vector<int> checked_fixed_set(const std::vector<int>& fixed, int n);

/// Throws std::invalid_argument naming the problem for a Poisson's ratio outside
/// (-1, 0.5), an open / non-manifold / inconsistently oriented surface, a
/// self-intersecting one (TetGen -d), or an inverted
/// one (negative enclosed volume: refused, not silently flipped, because the fixed and
/// contact regions the user chose refer to the given orientation).
void check_precompute_input(const TriangleMesh& surface_m, double poisson_ratio);

/// Throws std::invalid_argument unless the fixed vertices hold every body of the surface
/// against rigid motion: each connected component that encloses material (positive
/// signed volume; a cavity's wall, negative, belongs to the body around it) needs fixed
/// vertices that do not all lie on one line. The message names the component by its
/// size and one vertex, and says whether it floats or can rotate about a point or line.
void check_support_holds(const TriangleMesh& surface, const std::vector<int>& fixed);

/// The surface in units of L = largest bounding-box extent (thesis 2.2.5), snapped to
/// a 2^-36 grid so that the same object given in other units meshes bit for bit the same.
TriangleMesh unit_surface(const TriangleMesh& surface_m, double* length_scale_m);

/// A model with mesh, length scale, nu, the fixed / free partition and the nodal areas
/// set; GF blocks and provenance are left to the backend.
GFModel model_skeleton(const TriangleMesh& unit_mesh, double length_scale_m, double poisson_ratio,
                       const std::vector<int>& fixed);

/// Fills the provenance (method, mesh hash, tool version, time, source, details).
void stamp_provenance(GFModel& model, const std::string& method, const std::string& source,
                      const std::string& details);

}  // namespace deformable_gf
