// The embedded default model (the nodule, three constraint levels) loaded once per test
// binary, and a sphere tool pressed on its top.
#pragma once

#include <gtest/gtest.h>

#include <memory>

#include "deformable_gf/io/model_file.h"
#include "deformable_gf/simulation/simulation.h"
#include "../core/sphere_geometry.h"

namespace deformable_gf::test {

inline std::shared_ptr<const GFModel> default_model() {
  static const auto m = std::make_shared<const GFModel>(load_model(DGF_DEFAULT_MODEL));
  return m;
}

constexpr double kRadius = 0.01;  // [m] sphere tool

inline SimulationConfig sphere_config() {
  SimulationConfig c;
  SimulationTool t;
  t.name = "ball";
  t.parts.push_back(ToolPart{RigidTool::sphere(kRadius), Eigen::Isometry3d::Identity(), "ball"});
  c.tools.push_back(t);
  return c;
}

/// One frictionless point probe (the proxy is the closest surface point).
inline SimulationConfig probe_config() {
  SimulationConfig c;
  SimulationTool probe;
  probe.name = "probe";
  probe.point = true;
  probe.static_friction = probe.kinetic_friction = 0;
  c.tools.push_back(probe);
  return c;
}

/// The top vertex of the model [m].
inline Eigen::Vector3d top_point(const GFModel& m) {
  Eigen::Index top;
  m.mesh.vertices.row(2).maxCoeff(&top);
  return m.length_scale_m * m.mesh.vertices.col(top);
}

/// The sphere's pose with its lowest point `depth` [m] below the top vertex, offset
/// sideways by `dx` so that the contact patch is not symmetric.
inline Eigen::Isometry3d pressed(const GFModel& m, double depth, double dx = 0.0007) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = top_point(m) + Eigen::Vector3d(dx, -0.0004, kRadius - depth);
  return T;
}

/// A Simulation of `c` on the default model with the sphere pressed `depth` deep at time
/// t, solved and in contact.
inline std::unique_ptr<Simulation> pressed_simulation(const SimulationConfig& c, double depth, double t = 0) {
  auto sim = std::make_unique<Simulation>(c);
  sim->load_model(default_model());
  sim->set_tool_pose(0, pressed(sim->model(), depth), t);
  EXPECT_TRUE(sim->step(t).solved);
  EXPECT_FALSE(sim->solution().constrained.empty());
  return sim;
}

}  // namespace deformable_gf::test
