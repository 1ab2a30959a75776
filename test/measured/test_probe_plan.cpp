// Probe planning (thesis 6.2.1): the pressed set is the level's unheld vertices, the
// approach directions point into the object, the order is a permutation no longer than
// the input order, and bad input is refused by name.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <random>
#include <set>

#include "../core/tool_run.h"
#include "deformable_gf/measured/probe_plan.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/off_file.h"

using namespace deformable_gf;

namespace {

// Icosahedron subdivided `levels` times with every vertex pushed onto the sphere of radius r.
SubdivisionHierarchy sphere(int levels, double r) {
  SubdivisionHierarchy h = loop_subdivide(icosahedron(), levels);
  for (int v = 0; v < h.mesh.num_vertices(); ++v) h.mesh.vertices.col(v) = r * h.mesh.vertices.col(v).normalized();
  return h;
}

std::string tmp(const std::string& name) { return "/tmp/dgf_probe_plan_" + name; }

}  // namespace

TEST(ProbePlan, PressedVerticesAreTheLevelsUnheldVertices) {
  const SubdivisionHierarchy h = sphere(3, 0.05);
  write_off(tmp("sphere.off"), h.mesh);
  // Held: the vertices below z = -0.02 m (an independent selection by position).
  const test::ToolRun r = test::run(std::string(DGF_GF_PROBE_PLAN) + " --mesh " + tmp("sphere.off") +
                                    " --level 1 --fix-below 0,0,1,-0.02 --force 2 --output " + tmp("sphere.yaml"));
  ASSERT_EQ(r.status, 0) << r.output;
  const ProbePlan plan = read_probe_plan(tmp("sphere.yaml"));
  std::set<int> expected, got;
  for (int v = 0; v < h.mesh.num_vertices(); ++v)
    if (h.vertex_level[v] <= 1 && h.mesh.vertices(2, v) > -0.02) expected.insert(v);
  for (const ProbeTarget& t : plan.probes) got.insert(t.vertex);
  EXPECT_EQ(got, expected);
  EXPECT_EQ(got.size(), plan.probes.size()) << "a vertex is pressed twice";
  for (int v : plan.held) EXPECT_LE(h.mesh.vertices(2, v), -0.02);
  EXPECT_EQ(plan.level, 1);
  EXPECT_EQ(plan.press.kind, PressSpec::Kind::Force);
  EXPECT_EQ(plan.press.value, 2.0);
  for (const ProbeTarget& t : plan.probes) EXPECT_EQ(t.position_m, h.mesh.vertices.col(t.vertex));
}

// On a mesh inscribed in a sphere every face normal points at the centre of its
// circumcircle on the sphere, so the (area-weighted) vertex normal is within the largest
// angular circumradius of the adjacent faces of the radial direction; inward is -x/|x|.
TEST(ProbePlan, ApproachDirectionsPointInwardOnASphere) {
  const double R = 0.05;
  const SubdivisionHierarchy h = sphere(3, R);
  const ProbePlan plan = plan_probes(h, 1.0, 2, {}, {PressSpec::Kind::Depth, 0.003});
  ASSERT_EQ(static_cast<int>(plan.probes.size()), h.level_vertex_count[2]);
  std::vector<double> bound(h.mesh.num_vertices(), 0);
  for (int f = 0; f < h.mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = h.mesh.vertices.col(h.mesh.faces(0, f)), b = h.mesh.vertices.col(h.mesh.faces(1, f)),
                          c = h.mesh.vertices.col(h.mesh.faces(2, f));
    const double la = (b - c).norm(), lb = (c - a).norm(), lc = (a - b).norm();
    const double circumradius = la * lb * lc / (2 * ((b - a).cross(c - a)).norm());
    for (int k = 0; k < 3; ++k)
      bound[h.mesh.faces(k, f)] = std::max(bound[h.mesh.faces(k, f)], std::asin(circumradius / R));
  }
  for (const ProbeTarget& t : plan.probes) {
    const Eigen::Vector3d inward = -h.mesh.vertices.col(t.vertex).normalized();
    EXPECT_NEAR(t.approach.norm(), 1.0, 1e-12);
    const double angle = std::acos(std::clamp(t.approach.dot(inward), -1.0, 1.0));
    EXPECT_LE(angle, bound[t.vertex] + 1e-12) << "vertex " << t.vertex;
    // The probe's z axis along the approach.
    EXPECT_LT((approach_orientation(t.approach) * Eigen::Vector3d::UnitZ() - t.approach).norm(), 1e-12);
  }
}

TEST(ProbePlan, TourIsAPermutationNoLongerThanTheInputOrder) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int n : {1, 2, 3, 10, 60}) {
    Eigen::Matrix3Xd p(3, n);
    for (int i = 0; i < n; ++i) p.col(i) << u(rng), u(rng), u(rng);
    std::vector<int> order = short_path(p), identity(n);
    std::iota(identity.begin(), identity.end(), 0);
    std::vector<int> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(sorted, identity) << n << " points";
    double len = 0, given = 0;  // summed here, not by path_length
    for (int i = 1; i < n; ++i) {
      len += (p.col(order[i]) - p.col(order[i - 1])).norm();
      given += (p.col(i) - p.col(i - 1)).norm();
    }
    EXPECT_LE(len, given * (1 + 1e-12)) << n << " points";
  }
  // Shuffled points on a line: the shortest open path runs from one end to the other.
  std::vector<double> xs(40);
  for (double& x : xs) x = u(rng);
  Eigen::Matrix3Xd line = Eigen::Matrix3Xd::Zero(3, xs.size());
  for (size_t i = 0; i < xs.size(); ++i) line(0, i) = xs[i];
  const std::vector<int> o = short_path(line);
  const auto [lo, hi] = std::minmax_element(xs.begin(), xs.end());
  EXPECT_NEAR(path_length(line, o), *hi - *lo, 1e-12);

  // The plan reports both lengths, and its tour is a permutation of the pressed vertices.
  const ProbePlan plan = plan_probes(sphere(2, 0.05), 1.0, 2, {0, 1}, {PressSpec::Kind::Force, 1});
  double tour = 0;
  for (size_t k = 1; k < plan.probes.size(); ++k)
    tour += (plan.probes[k].position_m - plan.probes[k - 1].position_m).norm();
  EXPECT_NEAR(plan.tour_length_m, tour, 1e-12);
  EXPECT_LE(plan.tour_length_m, plan.input_order_length_m);
  EXPECT_LT(plan.tour_length_m, 0.5 * plan.input_order_length_m) << "2-opt should shorten a vertex-order tour a lot";
}

// Three directions per vertex: the inward normal first, then two tilted by the tilt angle
// from it and from each other's plane, spanning 3-space; the tour and its length as for one.
TEST(ProbePlan, ThreeDirectionsSpanSpace) {
  const SubdivisionHierarchy h = sphere(2, 0.05);
  const ProbePlan one = plan_probes(h, 1.0, 1, {}, {PressSpec::Kind::Force, 1});
  const ProbePlan three = plan_probes(h, 1.0, 1, {}, {PressSpec::Kind::Force, 1}, 3, 0.25);
  ASSERT_EQ(three.probes.size(), 3 * one.probes.size());
  EXPECT_EQ(three.tour_length_m, one.tour_length_m);
  for (size_t k = 0; k < one.probes.size(); ++k) {
    const ProbeTarget *t = &three.probes[3 * k];
    Eigen::Matrix3d d;
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(t[i].vertex, one.probes[k].vertex);
      EXPECT_EQ(t[i].position_m, one.probes[k].position_m);
      EXPECT_NEAR(t[i].approach.norm(), 1.0, 1e-12);
      d.col(i) = t[i].approach;
    }
    EXPECT_LT((t[0].approach - one.probes[k].approach).norm(), 1e-15);
    EXPECT_NEAR(std::acos(t[1].approach.dot(t[0].approach)), 0.25, 1e-9);
    EXPECT_NEAR(std::acos(t[2].approach.dot(t[0].approach)), 0.25, 1e-9);
    EXPECT_NEAR(std::abs(d.determinant()), std::pow(std::sin(0.25), 2), 1e-12);  // det(n, c n + s t1, c n + s t2) = s^2
  }
  write_probe_plan(tmp("three.yaml"), three, "test");
  const ProbePlan back = read_probe_plan(tmp("three.yaml"));
  EXPECT_EQ(back.directions, 3);
  EXPECT_EQ(back.tilt_rad, 0.25);
  ASSERT_EQ(back.probes.size(), three.probes.size());
  EXPECT_THROW(plan_probes(h, 1.0, 1, {}, {PressSpec::Kind::Force, 1}, 2, 0.25), std::invalid_argument);
  EXPECT_THROW(plan_probes(h, 1.0, 1, {}, {PressSpec::Kind::Force, 1}, 3, 2.0), std::invalid_argument);
}

TEST(ProbePlan, LengthScaleGivesMetres) {
  const SubdivisionHierarchy h = sphere(1, 1.0);
  const ProbePlan plan = plan_probes(h, 0.05, 1, {}, {PressSpec::Kind::Force, 1});
  for (const ProbeTarget& t : plan.probes) EXPECT_NEAR((t.position_m - 0.05 * h.mesh.vertices.col(t.vertex)).norm(), 0, 1e-15);
  write_probe_plan(tmp("rt.yaml"), plan, "test");
  const ProbePlan back = read_probe_plan(tmp("rt.yaml"));
  ASSERT_EQ(back.probes.size(), plan.probes.size());
  for (size_t k = 0; k < plan.probes.size(); ++k) {
    EXPECT_EQ(back.probes[k].vertex, plan.probes[k].vertex);
    EXPECT_EQ(back.probes[k].position_m, plan.probes[k].position_m);
    EXPECT_EQ(back.probes[k].approach, plan.probes[k].approach);
  }
  EXPECT_EQ(back.length_scale_m, 0.05);
  EXPECT_EQ(back.tour_length_m, plan.tour_length_m);
}

TEST(ProbePlan, BadInputIsRefusedByName) {
  const SubdivisionHierarchy h = sphere(2, 0.05);
  write_off(tmp("bad.off"), h.mesh);
  const std::string tool = std::string(DGF_GF_PROBE_PLAN) + " ";
  auto expect_error = [&](const std::string& args, const std::string& what) {
    const test::ToolRun r = test::run(tool + args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.output.find(what), std::string::npos) << args << "\n" << r.output;
  };
  const std::string mesh = "--mesh " + tmp("bad.off") + " ";
  const std::string out = " --output " + tmp("bad.yaml");
  expect_error(mesh + "--level 3 --fix-bottom 0.1 --force 1" + out, "level");
  expect_error(mesh + "--level 1 --fix-bottom 0.1 --force 1 --depth 0.01" + out, "exactly one of --depth");
  expect_error(mesh + "--level 1 --force 1" + out, "no held region");
  expect_error(mesh + "--level 1 --fix-bottom 0.1 --force -1" + out, "press force must be positive");
  expect_error(mesh + "--level 0 --fix-box -1,-1,-1,1,1,1 --force 1" + out, "every vertex of level 0 is held");
  expect_error(mesh + "--level one --fix-bottom 0.1 --force 1" + out, "not an integer");
  expect_error(mesh + "--level 1 --fix-bottom 0.1 --force 1 --output /nonexistent/plan.yaml", "does not exist");
  expect_error(mesh + "--level 1 --fix-bottom 0.1 --force 1 --output " + tmp("bad.off"), "input");
  expect_error(mesh + "--level 1 --axis y --force 1" + out, "--axis needs --fix-bottom");
  expect_error(mesh + "--level 1 --fix-bottom 0.1 --force 1 --tilt 0.2" + out, "--tilt needs --directions 3");
  expect_error(mesh + "--level 1 --fix-bottom 0.1 --force 1 --directions 2" + out, "directions must be 1 or 3");
  expect_error(mesh + "--level 1 --fix-bottom 0.1 --force 1 --speed 0.1" + out, "give both --seconds-per-press and --speed");
  // Not semi-regular: a level above 0 cannot be recovered.
  TriangleMesh shuffled = h.mesh;
  shuffled.vertices.col(0).swap(shuffled.vertices.col(shuffled.num_vertices() - 1));
  for (int f = 0; f < shuffled.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      int& v = shuffled.faces(k, f);
      v = v == 0 ? shuffled.num_vertices() - 1 : v == shuffled.num_vertices() - 1 ? 0 : v;
    }
  write_off(tmp("shuffled.off"), shuffled);
  expect_error("--mesh " + tmp("shuffled.off") + " --level 1 --fix-bottom 0.1 --force 1" + out, "gf_remesh");
  EXPECT_THROW(plan_probes(h, -1, 1, {}, {PressSpec::Kind::Force, 1}), std::invalid_argument);
  EXPECT_THROW(plan_probes(h, 1, 1, {100000}, {PressSpec::Kind::Force, 1}), std::invalid_argument);
  std::ofstream(tmp("junk.yaml")) << "format: something else\n";
  EXPECT_THROW(read_probe_plan(tmp("junk.yaml")), std::runtime_error);
}
