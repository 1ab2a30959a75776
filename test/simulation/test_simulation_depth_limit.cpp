// The depth limit (~max_penetration) against the analytic depth of the model's vertices
// inside a ball: it must see the deepest one whether or not the contact solution keeps
// it in contact. Hierarchical GFs can leave it out (its neighbours carry it clear), and
// a limit that looked at contact vertices only let deeper presses through, rendering
// forces past the last good one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "deformable_gf/contact/vertex_broadphase.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/multires/hierarchical_basis.h"
#include "deformable_gf/precompute/fem_precompute.h"
#include "sim_fixture.h"

using namespace deformable_gf;

namespace {

// The nodule's level-2 hierarchical GFs with the default (quadratic) tets: what
// `gf_precompute --builtin nodule --hierarchical-level 2` writes.
std::shared_ptr<const GFModel> quadratic_level2_nodule() {
  const SubdivisionHierarchy h = nodule(3);
  FemOptions opt;
  opt.hierarchy = std::make_shared<const HierarchicalBasis>(h);
  opt.hierarchical_level = 2;
  return std::make_shared<const GFModel>(precompute_fem(h.mesh, nodule_fixed_vertices(h.mesh), 0.4, opt));
}

struct Depths {
  double all = 0;       // deepest vertex with a GF column inside the ball, along its rest normal [m]
  double in_contact = 0;  // the same over the vertices of `S`
};

Depths depths(const GFModel& m, const Eigen::Matrix3Xd& normals, const Eigen::Vector3d& c, double r,
              const std::vector<int>& S) {
  Depths d;
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (!m.has_column(v)) continue;
    const double gap = test::sphere_gap(m.length_scale_m * m.mesh.vertices.col(v), normals.col(v), c, r);
    if (!(gap < 0)) continue;
    d.all = std::max(d.all, -gap);
    if (std::find(S.begin(), S.end(), v) != S.end()) d.in_contact = std::max(d.in_contact, -gap);
  }
  return d;
}

SimulationConfig ball_config(double r, ContactMode mode, double max_penetration) {
  SimulationConfig c = test::sphere_config();
  c.tools[0].parts[0].shape = RigidTool::sphere(r);
  c.shear_modulus = 3000;
  c.contact_mode = mode;
  c.max_penetration = max_penetration;
  return c;
}

constexpr double kRadius = 0.015;  // [m] a ball wide enough to press several coarse vertices

}  // namespace

// A straight press on the top, 0.2 mm a step, to 1.2 mm past the default limit (a quarter
// of the object's size): refused exactly when a vertex is deeper than the limit, and then
// the rendered force is the last good one. Then each frame where the deepest vertex was
// out of contact again, alone, under a limit between the deepest contact vertex and the
// deepest vertex: refused (frictionless contact has one solution, whatever came before).
TEST(SimulationDepthLimit, APressIsRefusedExactlyWhenAVertexIsDeeperThanMaxPenetration) {
  const auto model = quadratic_level2_nodule();
  ASSERT_FALSE(model->column_level.empty());
  const Eigen::Matrix3Xd normals = VertexBroadphase(*model).rest_normals();
  const double L = model->length_scale_m;
  const Eigen::Vector3d extent = L * (model->mesh.vertices.rowwise().maxCoeff() - model->mesh.vertices.rowwise().minCoeff());
  const double limit = 0.25 * extent.maxCoeff();
  const Eigen::Vector3d top = test::top_point(*model);
  const auto ball_at = [&](double d) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = top + Eigen::Vector3d(0, 0, kRadius - d);
    return T;
  };
  std::vector<std::pair<double, Depths>> out_of_contact;  // frictionless frames: press, depths
  for (ContactMode mode : {ContactMode::Frictionless, ContactMode::Sticking}) {
    SCOPED_TRACE(mode == ContactMode::Frictionless ? "frictionless" : "sticking");
    Simulation sim(ball_config(kRadius, mode, 0));
    sim.load_model(model);
    int refused = 0, accepted = 0;
    Eigen::Vector3d last_good = Eigen::Vector3d::Zero();
    double t = 0;
    for (double d = 0.0002; d <= limit + 0.0012; d += 0.0002) {
      const Eigen::Isometry3d T = ball_at(d);
      const double deepest = depths(*model, normals, T.translation(), kRadius, {}).all;
      if (std::abs(deepest - limit) < 1e-9) continue;  // the verdict is certain on either side
      t += 0.01;
      sim.set_tool_pose(0, T, t);
      bool solved = true;
      try {
        sim.step(t);
      } catch (const std::invalid_argument& e) {
        solved = false;
        EXPECT_NE(std::string(e.what()).find("max_penetration"), std::string::npos) << e.what();
      }
      const HapticBuffer& held = sim.haptic_buffer();
      if (deepest > limit) {
        EXPECT_FALSE(solved) << "a vertex " << deepest << " m deep was accepted (limit " << limit << " m), press " << d;
        ++refused;
        // the haptic loop holds the last good force, without stiffness
        EXPECT_LT((held.tool[0].f0 - last_good).norm(), 1e-12 * (1 + last_good.norm())) << "press " << d;
        EXPECT_EQ(held.K[0].norm(), 0.0);
        continue;
      }
      ASSERT_TRUE(solved) << "a press " << d << " m deep, its deepest vertex " << deepest << " m, was refused";
      ++accepted;
      last_good = held.tool[0].f0;
      const Depths x = depths(*model, normals, T.translation(), kRadius, sim.solution().constrained);
      if (mode == ContactMode::Frictionless && x.in_contact < x.all - 1e-6) out_of_contact.emplace_back(d, x);
    }
    EXPECT_GT(accepted, 30);
    EXPECT_GE(refused, 5);
  }
  // the case the limit must see happens on this model
  ASSERT_FALSE(out_of_contact.empty());
  for (const auto& [d, x] : out_of_contact) {
    Simulation sim(ball_config(kRadius, ContactMode::Frictionless, 0.5 * (x.in_contact + x.all)));
    sim.load_model(model);
    sim.set_tool_pose(0, ball_at(d), 0);
    EXPECT_THROW(sim.step(0), std::invalid_argument)
        << "press " << d << ": its deepest vertex is " << x.all << " m deep, its deepest contact vertex "
        << x.in_contact << " m";
  }
}
