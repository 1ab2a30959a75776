// The held (fixed) region options shared by the tools: --fix-bottom F [--axis x|y|z],
// --fix-below nx,ny,nz,d, --fix-box x0,y0,z0,x1,y1,z1, --fix-vertices FILE.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "cli_args.h"
#include "deformable_gf/mesh/vertex_selection.h"

namespace deformable_gf::cli {

inline const std::vector<std::string>& fixed_region_options() {
  static const std::vector<std::string> o{"--fix-bottom", "--axis", "--fix-below", "--fix-box", "--fix-vertices"};
  return o;
}

/// The vertices the given option selects (sorted), or nothing and `given` = false when
/// none of them is given. Two of them, or --axis without --fix-bottom, are refused.
inline std::vector<int> fixed_region(Args& args, const TriangleMesh& mesh, bool& given) {
  int selections = 0;
  for (const char* k : {"--fix-bottom", "--fix-below", "--fix-box", "--fix-vertices"})
    selections += static_cast<int>(args.count(k));
  if (selections > 1) throw std::invalid_argument("give only one fixed-region option");
  if (args.count("--axis") && !args.count("--fix-bottom")) throw std::invalid_argument("--axis needs --fix-bottom");
  given = selections == 1;
  if (args.count("--fix-bottom")) {
    const std::string ax = args.count("--axis") ? args["--axis"] : "z";
    if (ax != "x" && ax != "y" && ax != "z") throw std::invalid_argument("--axis must be x, y or z");
    return select_bottom_fraction(mesh, ax[0] - 'x', to_double("--fix-bottom", args["--fix-bottom"]));
  }
  if (args.count("--fix-below")) {
    const Eigen::VectorXd p = to_vector("--fix-below", args["--fix-below"], 4);
    return select_below_plane(mesh, p.head<3>(), p(3));
  }
  if (args.count("--fix-box")) {
    const Eigen::VectorXd b = to_vector("--fix-box", args["--fix-box"], 6);
    return select_in_box(mesh, b.head<3>(), b.tail<3>());
  }
  if (args.count("--fix-vertices")) return read_vertex_list(args["--fix-vertices"], mesh.num_vertices());
  return {};
}

/// The volume of the given region option (the one fixed_region selected from), for
/// --hold-interior; nothing when no option is given. --fix-vertices has no volume: refused.
inline std::optional<RegionVolume> fixed_region_volume(Args& args, const TriangleMesh& mesh) {
  if (args.count("--fix-vertices"))
    throw std::invalid_argument("--hold-interior needs a fixed region with a volume (--fix-bottom, --fix-below or "
                                "--fix-box): --fix-vertices lists surface vertices only");
  if (args.count("--fix-bottom"))
    return bottom_fraction_volume(mesh, (args.count("--axis") ? args["--axis"] : "z")[0] - 'x',
                                  to_double("--fix-bottom", args["--fix-bottom"]));
  if (args.count("--fix-below")) {
    const Eigen::VectorXd p = to_vector("--fix-below", args["--fix-below"], 4);
    return below_plane_volume(p.head<3>(), p(3));
  }
  if (args.count("--fix-box")) {
    const Eigen::VectorXd b = to_vector("--fix-box", args["--fix-box"], 6);
    return box_volume(b.head<3>(), b.tail<3>());
  }
  return std::nullopt;
}

}  // namespace deformable_gf::cli
