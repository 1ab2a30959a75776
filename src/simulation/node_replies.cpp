#include "deformable_gf/simulation/node_replies.h"

#include <stdexcept>

namespace deformable_gf {
namespace {

const char* const kNoModel = "no model loaded (call ~load_model)";

}  // namespace

ServiceReply load_model_reply(Simulation& sim, const std::string& path, const std::string& zones_path,
                              std::string& warning) {
  if (path.empty()) return {false, "load_model: empty path"};
  if (!zones_path.empty())
    return {false, "load_model: the node runs the zone file " + zones_path + "; restart it to change models"};
  try {
    warning = sim.load_model(path);
  } catch (const std::exception& e) {
    return {false, "load_model failed, keeping " + (sim.has_model() ? sim.model_path() : std::string("no model")) + ": " + e.what()};
  }
  return {true, "loaded " + path + " (" + sim.model().provenance.source + ")"};
}

ServiceReply set_level_reply(Simulation& sim, int level) {
  if (!sim.has_model()) return {false, kNoModel};
  try {
    sim.set_constraint_level(level);
  } catch (const std::invalid_argument& e) {
    return {false, e.what()};
  }
  return {true, sim.describe_level(sim.requested_level())};
}

ServiceReply reset_reply(Simulation& sim) {
  if (!sim.has_model()) return {false, kNoModel};
  try {
    sim.reset();  // no constraints, no warm start, empty buffer model, finest level
  } catch (const std::exception& e) {
    return {false, std::string("reset failed: ") + e.what()};
  }
  return {true, "reset to the rest state at constraint level " + std::to_string(sim.level())};
}

ServiceReply stiffness_reply(Simulation& sim, const Eigen::Vector3d& x, StiffnessQuery& out) {
  if (!sim.has_model()) return {false, kNoModel};
  try {
    const auto q = sim.stiffness(x);
    if (!q) return {false, "get_stiffness: the point is farther from the surface than the object's size"};
    out = *q;
  } catch (const std::exception& e) {
    return {false, std::string("get_stiffness failed: ") + e.what()};
  }
  return {true, out.support_weight > 0 ? "stiffness at the surface point closest to the query (partly on the rigid support)"
                                       : "stiffness at the surface point closest to the query"};
}

NodeStatus node_status(const Simulation& sim, HapticLoop* haptic, const ZonedObject* zones,
                       const std::vector<std::string>& tools_left_out, long callback_errors) {
  std::vector<bool> haptic_stale(sim.config().tools.size(), false);
  for (size_t t = 0; haptic && t < haptic_stale.size(); ++t) haptic_stale[t] = haptic->stale(static_cast<int>(t));
  NodeStatus s;
  Diagnostics& d = s.diagnostics;
  d = sim.diagnostics(haptic_stale, tools_left_out);
  if (zones) zones->diagnostics(d);
  if (sim.has_model()) {
    d.values.emplace_back("callback errors", std::to_string(callback_errors));
    if (haptic) haptic->diagnostics(d.values, d.problems);
  }
  s.level = !sim.has_model() ? StatusLevel::Error : d.problems.empty() ? StatusLevel::Ok : StatusLevel::Warn;
  s.message = d.problems.empty() ? "ok" : d.problems.front();
  return s;
}

}  // namespace deformable_gf
