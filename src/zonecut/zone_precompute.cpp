#include "deformable_gf/zonecut/zone_precompute.h"

#include <algorithm>
#include <filesystem>
#include <memory>
#include <numeric>
#include <optional>
#include <set>
#include <stdexcept>

#include "deformable_gf/common/atomic_file.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/precompute/rbvp_setup.h"

namespace deformable_gf {
namespace {

std::string zone_name(int k) { return "zone" + std::to_string(k); }

void check_holds(const ZoneCut& cut, int z, const std::vector<int>& fixed, const std::string& what) {
  try {
    check_support_holds(cut.zones[z], fixed);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(zone_name(z) + ": " + what + " does not hold it: " + e.what());
  }
}

}  // namespace

ZoneProblems zone_problems(const ZoneCut& cut, const std::vector<int>& support, SeamKind kind) {
  const int nz = static_cast<int>(cut.zones.size());
  std::set<int> held;
  for (int v : support) {
    if (v < 0 || v >= cut.surface.num_vertices())
      throw std::invalid_argument("support vertex " + std::to_string(v) + " is outside the cut surface's " +
                                  std::to_string(cut.surface.num_vertices()) + " vertices");
    held.insert(v);
  }
  ZoneProblems p;
  p.support.resize(nz);
  for (int z = 0; z < nz; ++z)
    for (size_t i = 0; i < cut.surface_vertex[z].size(); ++i)
      if (held.count(cut.surface_vertex[z][i])) p.support[z].push_back(static_cast<int>(i));
  for (const Seam& s : cut.seams) {
    Seam kept;
    kept.zone_a = s.zone_a;
    kept.zone_b = s.zone_b;
    kept.kind = kind;
    for (size_t j = 0; j < s.vertices_a.size(); ++j)
      if (!held.count(cut.surface_vertex[s.zone_a][s.vertices_a[j]])) {
        kept.vertices_a.push_back(s.vertices_a[j]);
        kept.vertices_b.push_back(s.vertices_b[j]);
      }
    if (!kept.vertices_a.empty()) p.seams.push_back(kept);
  }
  p.fixed = p.support;
  if (kind == SeamKind::Traction) {
    for (int z = 0; z < nz; ++z) {
      if (p.support[z].empty())
        throw std::invalid_argument(zone_name(z) + " has no support: with traction seams every zone needs its own "
                                    "(a fixed region that reaches it), or bond it by held seams to a zone that has one");
      check_holds(cut, z, p.support[z], "its support");
    }
    return p;
  }
  // Held seams: each zone's seam vertices join its fixed set; every group of zones
  // bonded by seams needs a support of its own (otherwise it floats as a whole).
  std::vector<int> group(nz);
  std::iota(group.begin(), group.end(), 0);
  std::function<int(int)> root = [&](int a) { return group[a] == a ? a : group[a] = root(group[a]); };
  for (const Seam& s : p.seams) {
    group[root(s.zone_a)] = root(s.zone_b);
    p.fixed[s.zone_a].insert(p.fixed[s.zone_a].end(), s.vertices_a.begin(), s.vertices_a.end());
    p.fixed[s.zone_b].insert(p.fixed[s.zone_b].end(), s.vertices_b.begin(), s.vertices_b.end());
  }
  for (int g = 0; g < nz; ++g) {
    std::string members;
    bool supported = false;
    for (int z = 0; z < nz; ++z)
      if (root(z) == g) {
        members += (members.empty() ? "" : ", ") + zone_name(z);
        supported = supported || !p.support[z].empty();
      }
    if (!members.empty() && !supported)
      throw std::invalid_argument("no support: " + members +
                                  (members.find(',') == std::string::npos ? " has" : " (bonded by held seams) have") +
                                  " none of their own and no held seam to a zone that has one");
  }
  for (int z = 0; z < nz; ++z) {
    std::sort(p.fixed[z].begin(), p.fixed[z].end());
    p.fixed[z].erase(std::unique(p.fixed[z].begin(), p.fixed[z].end()), p.fixed[z].end());
    check_holds(cut, z, p.fixed[z], "its support and held seams");
  }
  return p;
}

std::vector<Zone> precompute_zones(const ZoneCut& cut, const ZoneProblems& problems, SeamKind kind,
                                   double poisson_ratio, FemOptions options,
                                   const std::function<void(int zone, int count)>& progress,
                                   std::vector<FemSetup>* setups, std::vector<FemReport>* reports) {
  options.fixed_columns = kind == SeamKind::Held;
  const std::optional<RegionVolume> volume = options.hold_interior;
  const int nz = static_cast<int>(cut.zones.size());
  std::vector<Zone> zones;
  if (setups) setups->assign(nz, FemSetup{});
  if (reports) reports->assign(nz, FemReport{});
  for (int z = 0; z < nz; ++z) {
    if (progress) progress(z, nz);
    // The support's volume holds the nodes of the zones it reaches, hung on their support
    // (a held seam's vertices are fixed too, but its reactions are the seam's).
    const bool hold = volume && !problems.support[z].empty();
    options.hold_interior = hold ? volume : std::nullopt;
    options.hold_interior_on = hold ? problems.support[z] : std::vector<int>{};
    auto model = std::make_shared<const GFModel>(precompute_fem(cut.zones[z], problems.fixed[z], poisson_ratio, options,
                                                                reports ? &(*reports)[z] : nullptr,
                                                                setups ? &(*setups)[z] : nullptr));
    zones.emplace_back(model, 0.0, Eigen::Isometry3d::Identity(), zone_name(z));
  }
  return zones;
}

std::vector<Zone> precompute_zones_bem(const ZoneCut& cut, const ZoneProblems& problems, SeamKind kind,
                                       double poisson_ratio, BemOptions options,
                                       const std::function<void(int zone, int count)>& progress) {
  options.fixed_columns = kind == SeamKind::Held;
  const int nz = static_cast<int>(cut.zones.size());
  std::vector<Zone> zones;
  for (int z = 0; z < nz; ++z) {
    if (progress) progress(z, nz);
    zones.emplace_back(std::make_shared<const GFModel>(precompute_bem(cut.zones[z], problems.fixed[z], poisson_ratio, options)),
                       0.0, Eigen::Isometry3d::Identity(), zone_name(z));
  }
  return zones;
}

void check_zone_set_output(const std::string& folder, const std::string& zone_file, int count,
                           const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  const std::string yaml = (fs::path(folder) / zone_file).string();
  std::vector<std::string> models;
  for (int k = 0; k < count; ++k) models.push_back((fs::path(folder) / (zone_name(k) + ".h5")).string());
  for (const std::string& m : models) {
    refuse_overwriting_inputs(m, inputs);
    const ModelFileState st = model_file_state(m);
    if (st == ModelFileState::Other || st == ModelFileState::Partial)
      throw std::invalid_argument("'" + m + "' exists and is not a complete model file; remove it or choose another folder");
  }
  refuse_overwriting_inputs(yaml, inputs);
  refuse_overwriting_inputs(yaml, models);
  if (model_file_state(yaml) == ModelFileState::Complete)
    throw std::invalid_argument("'" + yaml + "' is a GF model file; refusing to write the zone file over it");
}

std::string write_zone_set(const std::string& folder, const std::string& zone_file, const std::vector<Zone>& zones,
                           const std::vector<Seam>& seams, const std::string& frame, double shear_modulus_pa,
                           const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  std::vector<ZoneFileEntry> entries;
  for (size_t k = 0; k < zones.size(); ++k) {
    if (!zones[k].model || zones[k].name != zone_name(static_cast<int>(k)))
      throw std::invalid_argument("write_zone_set: zone " + std::to_string(k) + " must have a model and be named " +
                                  zone_name(static_cast<int>(k)));
    ZoneFileEntry e;
    e.name = zones[k].name;
    e.model = e.name + ".h5";
    e.frame = frame;
    e.shear_modulus_pa = shear_modulus_pa;
    entries.push_back(e);
  }
  check_zone_set_output(folder, zone_file, static_cast<int>(zones.size()), inputs);
  for (size_t k = 0; k < zones.size(); ++k) save_model(*zones[k].model, (fs::path(folder) / entries[k].model).string());
  const std::string yaml = (fs::path(folder) / zone_file).string();
  write_zone_file(yaml, entries, seams);
  return yaml;
}

}  // namespace deformable_gf
