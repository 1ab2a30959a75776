#include "deformable_gf/simulation/simulation_config.h"

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include "deformable_gf/contact/haptic_buffer.h"

namespace deformable_gf {
namespace {

std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

// field >= 0 (or > 0), finite; the message names the field, the bound, the unit and the value.
void check(const char* field, double v, bool allow_zero, const char* unit) {
  if (std::isfinite(v) && v >= 0 && (allow_zero || v > 0)) return;
  throw std::invalid_argument(std::string(field) + " must be " + (allow_zero ? ">= 0" : "> 0") + " " + unit +
                              ", got " + num(v));
}

}  // namespace

std::string SimulationConfig::load_cost_models(const std::string& path) {
  std::string warning;
  for (bool spd : {true, false}) {
    const std::string file = path + (spd ? ".spd" : ".general");
    CostModel cm;
    try {
      cm = CostModel::load(file, spd);
    } catch (const std::exception&) {
      cm = CostModel::calibrate(spd);
      try {
        cm.save(file, spd);
      } catch (const std::exception& e) {
        warning = std::string(e.what()) + " (the calibration is redone at the next start)";
      }
    }
    (spd ? cost_spd : cost_general) = cm;
  }
  return warning;
}

void SimulationConfig::validate() const {
  check("shear_modulus", shear_modulus, false, "Pa");
  check("density", density, true, "kg/m^3");
  if (!gravity.allFinite()) throw std::invalid_argument("gravity must be finite [m/s^2]");
  if (max_passes < 1) throw std::invalid_argument("max_passes must be >= 1, got " + std::to_string(max_passes));
  if (max_contact_vertices < 1)
    throw std::invalid_argument("max_contact_vertices must be >= 1, got " + std::to_string(max_contact_vertices));
  check("max_update_seconds", max_update_seconds, true, "s (0: no budget)");
  check("max_penetration", max_penetration, true, "m (0: a quarter of the object size)");
  check("haptic_max_stiffness", haptic_max_stiffness, true, "N/m (0: no clamp)");
  check("pose_timeout", pose_timeout, true, "s (0: never stale)");
  check("probe_radius", probe_radius, false, "m");
  check("rigid_stiffness", rigid_stiffness, false, "N/m");
  for (int v : region_of_interest)
    if (v < 0) throw std::invalid_argument("region_of_interest has a negative vertex id " + std::to_string(v));
  if (tools.size() > static_cast<size_t>(kMaxHapticTools))
    throw std::invalid_argument("tools: at most " + std::to_string(kMaxHapticTools) + " tools, got " +
                                std::to_string(tools.size()));
  std::set<std::string> names;
  for (size_t i = 0; i < tools.size(); ++i) {
    const std::string where = "tools[" + std::to_string(i) + "] ('" + tools[i].name + "'): ";
    try {
      tools[i].validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(where + e.what());
    }
    if (!names.insert(tools[i].name).second) throw std::invalid_argument(where + "the name is used twice");
  }
}

void SimulationTool::validate() const {
  if (name.empty()) throw std::invalid_argument("has no name");
  if (point != parts.empty())
    throw std::invalid_argument(point ? "a point probe has no convex pieces" : "has no convex pieces");
  if (point && !(kinetic_friction >= 0 && kinetic_friction <= static_friction && std::isfinite(static_friction)))
    throw std::invalid_argument("needs 0 <= kinetic_friction <= static_friction");
}

}  // namespace deformable_gf
