// Observed surface points -> vertex displacements, and what the node's load check does
// with a noisy measured model.
#include <gtest/gtest.h>

#include <filesystem>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/model/model_health.h"
#include "deformable_gf/simulation/simulation.h"
#include "measured_fixture.h"

namespace deformable_gf::test {
namespace {

TEST(PointMapping, NormalMotionOfTheSurfaceReachesTheVertices) {
  // the rest surface moved outwards by delta along the vertex normals, seen as points
  // spread over every deformed triangle
  const TriangleMesh rest = rest_mesh(*truth_model(2));
  const Eigen::Matrix3Xd n = vertex_normals(rest);
  const double delta = 1e-4;
  const Eigen::Matrix3Xd moved = rest.vertices + delta * n;
  std::vector<Eigen::Vector3d> pts;
  for (int f = 0; f < rest.num_faces(); ++f)
    for (int a = 0; a <= 4; ++a)
      for (int b = 0; a + b <= 4; ++b) {
        const double w0 = a / 4.0, w1 = b / 4.0, w2 = 1 - w0 - w1;
        pts.push_back(w0 * moved.col(rest.faces(0, f)) + w1 * moved.col(rest.faces(1, f)) +
                      w2 * moved.col(rest.faces(2, f)));
      }
  pts.push_back(Eigen::Vector3d(1, 1, 1));  // background, far from the object: ignored
  Eigen::Matrix3Xd P(3, pts.size());
  for (size_t k = 0; k < pts.size(); ++k) P.col(k) = pts[k];
  const SurfaceRayCaster caster(rest, 1.0);
  PointMappingOptions o;
  o.max_distance_m = 10 * delta;
  const auto obs = map_points_to_vertices(caster, P, o);
  ASSERT_EQ(static_cast<int>(obs.size()), rest.num_vertices());
  for (const ObservedDisplacement& d : obs) {
    // along the normal as moved, up to the facets' turn against the vertex normal
    EXPECT_NEAR(n.col(d.vertex).dot(d.u_m), delta, 0.1 * delta) << "vertex " << d.vertex;
    EXPECT_LT((d.u_m - delta * n.col(d.vertex)).norm(), 0.3 * delta) << "vertex " << d.vertex;
  }
  // a vertex seen only through points on one of its triangles' far corners lacks weight
  Eigen::Matrix3Xd one(3, 1);
  const int f0 = 0;
  one.col(0) = 0.9 * moved.col(rest.faces(0, f0)) + 0.05 * moved.col(rest.faces(1, f0)) + 0.05 * moved.col(rest.faces(2, f0));
  const auto few = map_points_to_vertices(caster, one, o);
  ASSERT_EQ(few.size(), 1u);
  EXPECT_EQ(few[0].vertex, rest.faces(0, f0));
}

TEST(PointMapping, NormalPressesSeenAsPointsGiveTheNormalResponse) {
  // a depth camera's view: the deformed surface sampled on every triangle, no
  // correspondences; pressed along the inward normal at a few top vertices
  const auto truth = truth_model(3);
  const TriangleMesh rest = rest_mesh(*truth);
  const Eigen::Matrix3Xd n = vertex_normals(rest);
  const Eigen::MatrixXd pp = truth->xi_pp.to_double();
  std::vector<int> pressed(truth->free.end() - 4, truth->free.end());
  ProbeMeasurements m;
  for (int j : pressed)
    for (double f : {0.02, 0.04, 0.06}) {
      ProbePress p;
      p.id = static_cast<int>(m.presses.size());
      p.vertex = j;
      p.force_n = -f * n.col(j);
      const Eigen::Matrix3Xd moved = rest.vertices + truth_displacement(*truth, pp, j, p.force_n);
      std::vector<Eigen::Vector3d> pts;
      for (int t = 0; t < rest.num_faces(); ++t)
        for (int a = 0; a <= 4; ++a)
          for (int b = 0; a + b <= 4; ++b)
            pts.push_back(a / 4.0 * moved.col(rest.faces(0, t)) + b / 4.0 * moved.col(rest.faces(1, t)) +
                          (1 - a / 4.0 - b / 4.0) * moved.col(rest.faces(2, t)));
      p.points_m.resize(3, pts.size());
      for (size_t k = 0; k < pts.size(); ++k) p.points_m.col(k) = pts[k];
      m.presses.push_back(p);
    }
  MeasuredModelReport report;
  const GFModel est = estimate_measured_model(rest, m, estimate_options(*truth), &report);
  const Eigen::MatrixXd a = all_vertex_gf(est), b = all_vertex_gf(*truth);
  double e = 0, t = 0;
  for (int j : pressed)
    for (int i : truth->free) {
      const double na = n.col(i).dot(a.block<3, 3>(3 * i, 3 * j) * n.col(j));
      const double nb = n.col(i).dot(b.block<3, 3>(3 * i, 3 * j) * n.col(j));
      e += (na - nb) * (na - nb);
      t += nb * nb;
    }
  RecordProperty("normal_response_error", std::to_string(std::sqrt(e / t)));
  EXPECT_LT(std::sqrt(e / t), 0.15);  // the facets' turn against the vertex normals, and the tangential motion unseen
  for (const auto& c : report.pressed) EXPECT_EQ(c.rank, 1);
}

TEST(MeasuredModelLoad, APartlyPressedModelLoadsAndPressesOnlyItsColumns) {
  // the coarser levels pressed, the finest neither pressed nor inferred: a contactable
  // subset whose constraint levels Simulation builds as for any model
  const auto truth = truth_model(2);
  SessionOptions s;
  const std::vector<int> level = nodule(2).vertex_level;
  for (int v : truth->free)
    if (level[v] < 2) s.pressed.push_back(v);
  MeasuredModelOptions o = estimate_options(*truth);
  o.infer_odd = false;
  auto est = std::make_shared<const GFModel>(estimate_measured_model(rest_mesh(*truth), probe_session(*truth, s), o));
  ASSERT_EQ(est->columns, s.pressed);
  SimulationConfig c;
  c.shear_modulus = kShearModulus;
  Simulation sim(c);
  sim.load_model(est);
  EXPECT_TRUE(sim.has_model());
  // a prescribed press at a pressed vertex gives the truth's force (noise-free columns)
  CapacitanceSolver exact(truth, kShearModulus), measured(est, kShearModulus);
  const std::vector<int> S = {s.pressed.back()};
  exact.set_constraints(S);
  measured.set_constraints(S);
  const Eigen::Matrix3Xd u = Eigen::Vector3d(0, 0, -0.001);
  const Eigen::Vector3d f = exact.solve(u).force;
  EXPECT_LT((measured.solve(u).force - f).norm(), 1e-9 * f.norm());
  // a vertex without a column cannot be constrained
  const int unpressed = *std::find_if(truth->free.begin(), truth->free.end(), [&](int v) { return level[v] == 2; });
  EXPECT_THROW(measured.set_constraints({unpressed}), std::exception);
}

TEST(MeasuredModelLoad, AnIndefiniteNoisyModelIsRefusedUnlessSymmetrised) {
  const auto truth = truth_model(2);
  SessionOptions s;
  s.displacement_noise_m = 0.3 * peak_displacement(*truth, s.force_n);
  const GFModel est = estimate_measured_model(rest_mesh(*truth), probe_session(*truth, s), estimate_options(*truth));
  ASSERT_EQ(model_health(est).verdict, HealthVerdict::Indefinite);
  char tmpl[] = "/tmp/dgf_measured_XXXXXX";
  const std::string path = std::string(mkdtemp(tmpl)) + "/noisy.h5";
  save_model(est, path);
  SimulationConfig c;
  c.shear_modulus = kShearModulus;
  Simulation refuse(c);
  EXPECT_THROW(refuse.load_model(path), std::runtime_error);
  EXPECT_FALSE(refuse.has_model());
  c.indefinite_model = IndefinitePolicy::Symmetrize;
  Simulation symmetrise(c);
  EXPECT_NE(symmetrise.load_model(path), "");  // the health report as a warning
  EXPECT_TRUE(symmetrise.has_model());
}

}  // namespace
}  // namespace deformable_gf::test
