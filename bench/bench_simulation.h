// The Simulation the node runs, configured for a bench: one ball tool, every frame at the
// finest constraint level (nothing degraded), so the bench times the user's whole step.
#pragma once

#include "deformable_gf/simulation/simulation.h"

namespace deformable_gf::bench {

inline SimulationConfig ball_simulation_config(const GFModel& m, double radius, double shear_modulus,
                                               ContactMode mode = ContactMode::Frictionless) {
  SimulationConfig config;
  config.shear_modulus = shear_modulus;
  config.contact_mode = mode;
  config.max_contact_vertices = m.num_vertices();
  SimulationTool ball;
  ball.name = "ball";
  ball.parts.push_back(ToolPart{RigidTool::sphere(radius), Eigen::Isometry3d::Identity(), "ball"});
  config.tools.push_back(ball);
  return config;
}

}  // namespace deformable_gf::bench
