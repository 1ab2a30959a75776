// What the deformable_sim node answers, ROS-free: the replies of its services (success
// and the text a caller reads) and its diagnostics status. The node only converts them.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "deformable_gf/realtime/haptic_loop.h"
#include "deformable_gf/simulation/simulation.h"
#include "deformable_gf/simulation/zoned_object.h"

namespace deformable_gf {

struct ServiceReply {
  bool success = false;
  std::string message;
};

/// ~load_model: the model file `path` into `sim` (Simulation::load_model, its warning
/// into `warning`), refused for an empty path and while a zone file (`zones_path`, ""
/// if none) is the object. On failure the model in force stays.
ServiceReply load_model_reply(Simulation& sim, const std::string& path, const std::string& zones_path,
                              std::string& warning);
/// ~set_constraint_level: requests `level` (in force from the next solve on); the
/// message describes the level, or says why it is refused. Needs a model.
ServiceReply set_level_reply(Simulation& sim, int level);
/// ~reset: the rest state at the finest level (Simulation::reset).
ServiceReply reset_reply(Simulation& sim);
/// ~get_stiffness: the stiffness at the surface point closest to `x` [m] into `out`;
/// refused farther from the surface than the object's size.
ServiceReply stiffness_reply(Simulation& sim, const Eigen::Vector3d& x, StiffnessQuery& out);

enum class StatusLevel { Ok, Warn, Error };

/// The node's diagnostics: the simulation's values (a tool also stale where the haptic
/// loop's own pose timeout says so), then the zones', then callback errors and the
/// haptic loop's; `haptic` and `zones` may be null. Error without a model, else Warn
/// when there is a problem; the message is the first problem, or "ok".
struct NodeStatus {
  Diagnostics diagnostics;
  StatusLevel level = StatusLevel::Ok;
  std::string message;
};
NodeStatus node_status(const Simulation& sim, HapticLoop* haptic, const ZonedObject* zones,
                       const std::vector<std::string>& tools_left_out, long callback_errors);

}  // namespace deformable_gf
