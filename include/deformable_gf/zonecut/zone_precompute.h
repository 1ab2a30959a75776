// The zones of a cut precomputed by FEM or BEM (gf_zones): each zone's reference BVP holds the
// object's own support where it falls on the zone, and its seam vertices free (traction
// seams, 5.1.2) or held (held seams, 5.1.3, with the fixed-vertex columns).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "deformable_gf/multizone/zone_file.h"
#include "deformable_gf/precompute/bem_precompute.h"
#include "deformable_gf/precompute/fem_precompute.h"
#include "deformable_gf/zonecut/plane_cut.h"

namespace deformable_gf {

/// Each zone's RBVP: its fixed vertices (zone ids, sorted) and the seams with the
/// support's vertices left out of them.
struct ZoneProblems {
  std::vector<std::vector<int>> fixed;  ///< per zone: own support, plus held seam vertices
  std::vector<std::vector<int>> support;  ///< per zone: the object's support only
  std::vector<Seam> seams;              ///< the cut's seams of `kind`, support pairs left out
};

/// The RBVPs of the cut's zones for the object's support `support` (ids in
/// cut.surface). A seam pair on the support is the support's in both zones (left out of
/// the seam). Throws std::invalid_argument naming the zone for a support id out of
/// range, and for a zone that would not be held: with traction seams, a zone whose own
/// support does not hold it (check_support_holds: none, or all on one line); with held
/// seams, a group of zones connected by seams none of which has a support of its own.
ZoneProblems zone_problems(const ZoneCut& cut, const std::vector<int>& support, SeamKind kind);

/// The zones' GF models by FEM (precompute_fem; fixed-vertex columns on for held seams),
/// zone k named "zone<k>"; `progress(k, count)` is called before each zone. The zones'
/// shear modulus is left 0 (the GFs are for G = 1). With options.hold_interior (the
/// support's volume), each zone with a support of its own also holds its tetrahedral
/// nodes inside the volume, their reactions spread over its support vertices only (not
/// its held seam); a zone without support holds none. `setups` and `reports`, if
/// given, receive each zone's FEM problem (for direct-solve verification) and report
/// (held interior nodes, warnings).
std::vector<Zone> precompute_zones(const ZoneCut& cut, const ZoneProblems& problems, SeamKind kind,
                                   double poisson_ratio, FemOptions options,
                                   const std::function<void(int zone, int count)>& progress = {},
                                   std::vector<FemSetup>* setups = nullptr, std::vector<FemReport>* reports = nullptr);

/// The zones' GF models by BEM (precompute_bem, which refuses a zone its support does not
/// hold; fixed-vertex columns on for held seams), as precompute_zones.
std::vector<Zone> precompute_zones_bem(const ZoneCut& cut, const ZoneProblems& problems, SeamKind kind,
                                       double poisson_ratio, BemOptions options,
                                       const std::function<void(int zone, int count)>& progress = {});

/// The checks write_zone_set makes before it writes, for `count` zones named "zone<k>":
/// callable before the precompute, so that a bad output is refused before the work.
void check_zone_set_output(const std::string& folder, const std::string& zone_file, int count,
                           const std::vector<std::string>& inputs);

/// Writes the zones' models to `folder`/<name>.h5 and the zone file `folder`/`zone_file`
/// naming them (relative paths), every zone on `frame` with no offset and shear modulus
/// `shear_modulus_pa` (0: left to the reader's default). Refuses, before writing anything,
/// to overwrite any path in `inputs`, a model file over a file that is not a GF model and
/// the zone file over a GF model. Returns the zone file's path.
std::string write_zone_set(const std::string& folder, const std::string& zone_file, const std::vector<Zone>& zones,
                           const std::vector<Seam>& seams, const std::string& frame, double shear_modulus_pa,
                           const std::vector<std::string>& inputs);

}  // namespace deformable_gf
