// Simulation's constraint levels: requested levels, refusals, and graceful degradation
// (thesis 3.6.2) under a contact-vertex budget and a capacitance-update time budget.
#include <gtest/gtest.h>

#include "sim_fixture.h"

using namespace deformable_gf;
using test::default_model;
using test::pressed;

TEST(SimulationLevels, TheDefaultModelHasFourLevelsAndRefusesAFifth) {
  Simulation sim(test::sphere_config());
  sim.load_model(default_model());
  EXPECT_EQ(sim.finest_level(), 3);
  try {
    sim.set_constraint_level(4);
    ADD_FAILURE() << "level 4 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("constraint level 4 is above the model's finest level 3"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(sim.requested_level(), 3);
  sim.set_constraint_level(1);
  sim.set_tool_pose(0, pressed(sim.model(), 0.002), 0);
  const StepResult r = sim.step(0);
  EXPECT_EQ(r.level, 1);
  // level 1 constrains only vertices that are nodes of level <= 1
  for (int v : sim.solution().constrained) EXPECT_LE(sim.model().vertex_level[v], 1) << v;
  sim.reset();
  EXPECT_EQ(sim.level(), 3);
  EXPECT_TRUE(sim.solution().constrained.empty());
}

TEST(SimulationLevels, TooManyContactVerticesLowerTheLevel) {
  SimulationConfig c = test::sphere_config();
  Simulation fine(c);
  fine.load_model(default_model());
  fine.set_tool_pose(0, pressed(fine.model(), 0.003), 0);
  fine.step(0);
  const size_t at_finest = fine.solution().constrained.size();
  ASSERT_GT(at_finest, 3u);

  c.max_contact_vertices = 3;
  Simulation sim(c);
  sim.load_model(default_model());
  sim.set_tool_pose(0, pressed(sim.model(), 0.003), 0);
  const StepResult r = sim.step(0);
  ASSERT_TRUE(r.solved);
  EXPECT_LT(r.level, sim.finest_level());
  EXPECT_LE(sim.solution().constrained.size(), 3u);
  EXPECT_GT(r.tool_force_object[0].z(), 0);
  EXPECT_GT(sim.counters().budget_exceeded, 0);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("exceed max_contact_vertices = 3"), std::string::npos) << r.warnings[0];
}

TEST(SimulationLevels, ATinyUpdateBudgetLowersTheLevel) {
  SimulationConfig c = test::sphere_config();
  c.max_update_seconds = 1e-12;  // below any predicted capacitance update (2.3.7)
  // the first frame starts from no contact: nothing to update, the finest level
  const auto p = test::pressed_simulation(c, 0.002);
  Simulation& sim = *p;
  EXPECT_EQ(sim.level(), sim.finest_level());
  // the next frame's predicted update for this contact set is over the budget
  sim.set_tool_pose(0, pressed(sim.model(), 0.0025), 0.01);
  const StepResult r = sim.step(0.01);
  ASSERT_TRUE(r.solved);
  EXPECT_LT(r.level, sim.finest_level());
  EXPECT_EQ(sim.level(), r.level);
  EXPECT_EQ(sim.requested_level(), sim.finest_level());  // every frame starts at the requested level
  bool said = false;
  for (const std::string& w : r.warnings) said = said || w.find("exceeds max_update_seconds") != std::string::npos;
  EXPECT_TRUE(said);
}
