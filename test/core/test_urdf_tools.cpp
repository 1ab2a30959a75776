// Tools from URDF: primitives, meshes as hulls and decompositions, poses, wrenches and
// bad input, checked against geometry computed here without urdfdom or Bullet.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "deformable_gf/contact/unilateral_contact.h"
#include "deformable_gf/contact/urdf_tools.h"
#include "fixtures.h"

using namespace deformable_gf;
namespace fs = std::filesystem;

namespace {

/// A fresh directory for the test's files.
fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("dgf_urdf_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

/// URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Isometry3d pose(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX())).toRotationMatrix();
  T.translation() = xyz;
  return T;
}

double box_distance(const Eigen::Vector3d& q, const Eigen::Vector3d& h) {
  const Eigen::Vector3d d = q.cwiseAbs() - h;
  return d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0);
}

double cylinder_distance(const Eigen::Vector3d& q, double r, double half_height) {
  const double dr = q.head<2>().norm() - r, dz = std::abs(q.z()) - half_height;
  return Eigen::Vector2d(std::max(dr, 0.0), std::max(dz, 0.0)).norm() + std::min(std::max(dr, dz), 0.0);
}

/// Smallest signed distance over the link's parts.
double link_distance(const ToolLink& l, const Eigen::Vector3d& p) {
  double d = INFINITY;
  for (const ToolPart& part : l.parts) d = std::min(d, part.shape.query(p).signed_distance);
  return d;
}

std::string robot(const std::string& links) { return "<robot name=\"r\">" + links + "</robot>"; }

std::string mesh_link(const std::string& filename, const std::string& scale = "1 1 1") {
  return robot("<link name=\"m\"><collision><geometry><mesh filename=\"" + filename + "\" scale=\"" + scale +
               "\"/></geometry></collision></link>");
}

/// OBJ of a U-shaped solid of unit boxes: base [0,3]x[0,1]x[0,1], arms [0,1] and [2,3] x [1,2]
/// x [0,1] (notch [1,2]x[1,2]); each unit face split into n x n squares, outward triangles.
std::string u_shape_obj(int n) {
  auto solid = [n](int i, int j, int k) {
    if (k < 0 || k >= n || i < 0 || i >= 3 * n || j < 0 || j >= 2 * n) return false;
    return j < n || i < n || i >= 2 * n;
  };
  std::map<std::array<int, 3>, int> id;
  std::ostringstream v, f;
  auto vertex = [&](std::array<int, 3> c) {
    auto it = id.find(c);
    if (it != id.end()) return it->second;
    const int i = static_cast<int>(id.size()) + 1;
    v << "v " << double(c[0]) / n << " " << double(c[1]) / n << " " << double(c[2]) / n << "\n";
    return id[c] = i;
  };
  for (int i = 0; i < 3 * n; ++i)
    for (int j = 0; j < 2 * n; ++j)
      for (int k = 0; k < n; ++k) {
        if (!solid(i, j, k)) continue;
        for (int ax = 0; ax < 3; ++ax)
          for (int s : {-1, 1}) {
            std::array<int, 3> nb{i, j, k}, base{i, j, k};
            nb[ax] += s;
            if (solid(nb[0], nb[1], nb[2])) continue;
            if (s > 0) base[ax] += 1;
            const int u = (ax + 1) % 3, w = (ax + 2) % 3;
            std::array<std::array<int, 3>, 4> c{base, base, base, base};
            c[1][u] += 1, c[2][u] += 1, c[2][w] += 1, c[3][w] += 1;  // (u, w, ax) is right-handed
            int q[4];
            for (int m = 0; m < 4; ++m) q[m] = vertex(c[m]);
            if (s > 0) f << "f " << q[0] << " " << q[1] << " " << q[2] << "\nf " << q[0] << " " << q[2] << " " << q[3] << "\n";
            else f << "f " << q[0] << " " << q[2] << " " << q[1] << "\nf " << q[0] << " " << q[3] << " " << q[2] << "\n";
          }
      }
  return v.str() + f.str();
}

const char* kCubeObj =  // unit cube [-1,1]^3
    "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
    "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";

}  // namespace

TEST(UrdfTools, PrimitivesWithOriginsGiveAnalyticDistancesInTheLinkFrame) {
  const std::string xml = robot(R"(
    <link name="tool">
      <collision name="blade"><origin xyz="0.01 0 0.002" rpy="0.1 -0.2 0.3"/><geometry><box size="0.02 0.04 0.06"/></geometry></collision>
      <collision name="ball"><origin xyz="0 0.05 0"/><geometry><sphere radius="0.015"/></geometry></collision>
      <collision name="shaft"><origin xyz="0 0 -0.06" rpy="1.5707963267948966 0 0.4"/><geometry><cylinder radius="0.01" length="0.08"/></geometry></collision>
    </link>
    <link name="handle"><collision><geometry><sphere radius="0.02"/></geometry></collision></link>
    <link name="marker"/>
    <joint name="j1" type="fixed"><parent link="tool"/><child link="handle"/></joint>
    <joint name="j2" type="fixed"><parent link="tool"/><child link="marker"/></joint>)");
  const std::vector<ToolLink> all = tools_from_urdf(xml);
  ASSERT_EQ(all.size(), 2u);  // the link without collision geometry is left out
  EXPECT_EQ(all[0].link, "handle");
  EXPECT_EQ(all[1].link, "tool");
  std::vector<ToolLink> tools = tools_from_urdf(xml, {"tool"});
  ASSERT_EQ(tools.size(), 1u);
  ToolLink& tool = tools[0];
  ASSERT_EQ(tool.parts.size(), 3u);
  EXPECT_EQ(tool.parts[0].name, "link 'tool' collision 'blade'");

  const Eigen::Isometry3d link = pose(Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(0.5, 0.7, -1.1));
  set_link_pose(tool, link);
  const Eigen::Isometry3d blade = link * pose(Eigen::Vector3d(0.01, 0, 0.002), Eigen::Vector3d(0.1, -0.2, 0.3));
  const Eigen::Isometry3d ball = link * pose(Eigen::Vector3d(0, 0.05, 0), Eigen::Vector3d::Zero());
  const Eigen::Isometry3d shaft = link * pose(Eigen::Vector3d(0, 0, -0.06), Eigen::Vector3d(M_PI / 2, 0, 0.4));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-0.07, 0.07);
  int inside = 0;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d p = link * Eigen::Vector3d(U(rng), U(rng), U(rng));
    const double db = box_distance(blade.inverse() * p, Eigen::Vector3d(0.01, 0.02, 0.03));
    const double ds = (ball.inverse() * p).norm() - 0.015;
    const double dc = cylinder_distance(shaft.inverse() * p, 0.01, 0.04);
    EXPECT_NEAR(tool.parts[0].shape.query(p).signed_distance, db, 1e-8) << i;
    EXPECT_NEAR(tool.parts[1].shape.query(p).signed_distance, ds, 1e-9) << i;
    // EPA converges on a curved side to ~1e-8 m inside the cylinder; GJK outside is exact
    EXPECT_NEAR(tool.parts[2].shape.query(p).signed_distance, dc, dc < 0 ? 1e-7 : 1e-8) << i;
    inside += db < 0 || dc < 0 || ds < 0;
  }
  // chosen points: box face centre out along the blade's x, the sphere's top, the shaft's cap
  const Eigen::Vector3d on_blade = blade * Eigen::Vector3d(0.01 + 0.003, 0, 0);
  EXPECT_NEAR(tool.parts[0].shape.query(on_blade).signed_distance, 0.003, 1e-9);
  const Eigen::Vector3d in_blade = blade * Eigen::Vector3d(0.007, 0.001, -0.002);  // 3 mm inside the +x face
  EXPECT_NEAR(tool.parts[0].shape.query(in_blade).signed_distance, -0.003, 1e-8);
  const Eigen::Vector3d beyond_cap = shaft * Eigen::Vector3d(0.002, 0.003, 0.04 + 0.005);
  EXPECT_NEAR(tool.parts[2].shape.query(beyond_cap).signed_distance, 0.005, 1e-8);
  // the cylinder's axis (part z) is the link's -y after rpy (pi/2, 0, 0.4): a point 0.03 m
  // along link -y rotated by yaw 0.4 from the shaft centre is inside, 0.05 m is 0.01 m out
  const Eigen::Vector3d axis = (link.linear() * pose(Eigen::Vector3d::Zero(), Eigen::Vector3d(M_PI / 2, 0, 0.4)).linear()).col(2);
  EXPECT_NEAR(tool.parts[2].shape.query(shaft.translation() + 0.05 * axis).signed_distance, 0.01, 1e-8);
  EXPECT_GT(inside, 15);
}

TEST(UrdfTools, MeshHullsEqualTheAnalyticBoxAndTetrahedron) {
  const fs::path dir = temp_dir("hull");
  write(dir / "cube.obj", kCubeObj);
  // tetrahedron (0,0,0), (a,0,0), (0,a,0), (0,0,a), a = 0.04, as ASCII STL (outward facets)
  write(dir / "tet.stl",
        "solid t\n"
        "facet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 0 0.04 0\nvertex 0.04 0 0\nendloop\nendfacet\n"
        "facet normal 0 -1 0\nouter loop\nvertex 0 0 0\nvertex 0.04 0 0\nvertex 0 0 0.04\nendloop\nendfacet\n"
        "facet normal -1 0 0\nouter loop\nvertex 0 0 0\nvertex 0 0 0.04\nvertex 0 0.04 0\nendloop\nendfacet\n"
        "facet normal 1 1 1\nouter loop\nvertex 0.04 0 0\nvertex 0 0.04 0\nvertex 0 0 0.04\nendloop\nendfacet\n"
        "endsolid t\n");
  write(dir / "tools.urdf", robot(R"(
    <link name="cube"><collision><origin xyz="0.01 0.02 0" rpy="0 0 0.5"/>
      <geometry><mesh filename="cube.obj" scale="0.01 0.02 0.03"/></geometry></collision></link>
    <link name="tet"><collision><geometry><mesh filename="package://probes/meshes/tet.stl"/></geometry></collision></link>
    <joint name="j" type="fixed"><parent link="cube"/><child link="tet"/></joint>)"));
  const PathResolver resolve = [&](const std::string& uri) {
    return uri == "package://probes/meshes/tet.stl" ? (dir / "tet.stl").string() : std::string();
  };
  std::vector<ToolLink> tools = tools_from_urdf_file((dir / "tools.urdf").string(), {}, resolve);
  ASSERT_EQ(tools.size(), 2u);
  ASSERT_EQ(tools[0].parts.size(), 1u);  // convex: Auto keeps the hull
  ASSERT_EQ(tools[1].parts.size(), 1u);
  const Eigen::Isometry3d link = pose(Eigen::Vector3d(0, 0, 0.1), Eigen::Vector3d(0.3, 0, 0));
  set_link_pose(tools[0], link);
  set_link_pose(tools[1], link);
  const Eigen::Isometry3d part = link * pose(Eigen::Vector3d(0.01, 0.02, 0), Eigen::Vector3d(0, 0, 0.5));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-0.08, 0.08);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p = part * Eigen::Vector3d(U(rng), U(rng), U(rng));
    const double d = box_distance(part.inverse() * p, Eigen::Vector3d(0.01, 0.02, 0.03));
    EXPECT_NEAR(tools[0].parts[0].shape.query(p).signed_distance, d, 1e-8) << i;
  }
  // tetrahedron: beyond the slanted face's centre and beyond the x = 0 face
  const double a = 0.04, t = 0.03;
  EXPECT_NEAR(tools[1].parts[0].shape.query(link * Eigen::Vector3d(t, t, t)).signed_distance, (3 * t - a) / std::sqrt(3.0), 1e-9);
  EXPECT_NEAR(tools[1].parts[0].shape.query(link * Eigen::Vector3d(-0.005, 0.2 * a, 0.2 * a)).signed_distance, 0.005, 1e-9);
  // the same mesh through file:// and an absolute path, without a resolver
  for (const std::string& f : {"file://" + (dir / "tet.stl").string(), (dir / "tet.stl").string()})
    EXPECT_EQ(tools_from_urdf(mesh_link(f)).at(0).parts.size(), 1u) << f;
  fs::remove_all(dir);
}

TEST(UrdfTools, NonConvexMeshIsDecomposedSoTheNotchIsFree) {
  const fs::path dir = temp_dir("hacd");
  write(dir / "u.obj", u_shape_obj(3));
  const std::string xml = mesh_link((dir / "u.obj").string(), "0.01 0.01 0.01");
  const Eigen::Vector3d notch(0.015, 0.015, 0.005);
  const std::vector<Eigen::Vector3d> solid = {{0.005, 0.005, 0.005}, {0.015, 0.005, 0.005}, {0.025, 0.005, 0.005},
                                              {0.005, 0.015, 0.005}, {0.025, 0.015, 0.005}, {0.025, 0.019, 0.009}};
  UrdfToolOptions hull_only;
  hull_only.mesh = MeshCollision::ConvexHull;
  const ToolLink hull = tools_from_urdf(xml, {}, {}, hull_only).at(0);
  ASSERT_EQ(hull.parts.size(), 1u);
  EXPECT_NEAR(hull.parts[0].shape.query(notch).signed_distance, -0.005, 1e-9);  // the hull fills the notch

  for (MeshCollision mode : {MeshCollision::Auto, MeshCollision::Decompose}) {
    UrdfToolOptions opt;
    opt.mesh = mode;
    const ToolLink u = tools_from_urdf(xml, {}, {}, opt).at(0);
    ASSERT_GE(u.parts.size(), 2u);
    ASSERT_LE(u.parts.size(), 32u);
    for (const ToolPart& part : u.parts) EXPECT_GT(part.shape.query(notch).signed_distance, 0.004) << part.name;
    for (const Eigen::Vector3d& p : solid) EXPECT_LT(link_distance(u, p), 0) << p.transpose();
    // the notch's walls: just outside them is free, just inside them is solid
    EXPECT_GT(link_distance(u, Eigen::Vector3d(0.0105, 0.015, 0.005)), 0);
    EXPECT_LT(link_distance(u, Eigen::Vector3d(0.0095, 0.015, 0.005)), 0);
  }
  UrdfToolOptions two;
  two.mesh = MeshCollision::Decompose;
  two.max_hulls = 2;
  EXPECT_LE(tools_from_urdf(xml, {}, {}, two).at(0).parts.size(), 2u);
  // a convex mesh under Decompose stays in one piece
  write(dir / "cube.obj", kCubeObj);
  EXPECT_EQ(tools_from_urdf(mesh_link((dir / "cube.obj").string()), {}, {}, two).at(0).parts.size(), 1u);
  fs::remove_all(dir);
}

TEST(UrdfTools, LinkWrenchSumsPartWrenchesAboutTheLinkOrigin) {
  ToolLink l = tools_from_urdf(robot(R"(<link name="l">
      <collision><origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/><geometry><sphere radius="0.1"/></geometry></collision>
      <collision><origin xyz="0 2 0"/><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>)")).at(0);
  ASSERT_EQ(l.parts.size(), 2u);
  // by hand: part 0 rotated 90 deg about z at (1,0,0): f (1,0,0) -> (0,1,0), t (0,0,1) -> (0,0,1),
  // plus (1,0,0) x (0,1,0) = (0,0,1); part 1 at (0,2,0): f (0,0,3), (0,2,0) x (0,0,3) = (6,0,0)
  Eigen::Vector3d F, T;
  link_wrench(l, {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, 3)}, {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero()}, F, T);
  EXPECT_TRUE(F.isApprox(Eigen::Vector3d(0, 1, 3), 1e-12)) << F.transpose();
  EXPECT_TRUE(T.isApprox(Eigen::Vector3d(6, 0, 2), 1e-12)) << T.transpose();
  // a force f (link frame) applied at link point x on part 0 gives x cross f about the link origin
  const Eigen::Vector3d f(0.3, -1.2, 0.7), x(1.2, 0.4, -0.3);
  const Eigen::Isometry3d P = l.parts[0].part_to_link;
  const Eigen::Vector3d fp = P.linear().transpose() * f, xp = P.inverse() * x;
  link_wrench(l, {fp, Eigen::Vector3d::Zero()}, {xp.cross(fp), Eigen::Vector3d::Zero()}, F, T);
  EXPECT_TRUE(F.isApprox(f, 1e-12));
  EXPECT_TRUE(T.isApprox(x.cross(f), 1e-12)) << T.transpose();
  test::expect_msg([&] { link_wrench(l, {f}, {f}, F, T); }, "has 2 parts but 1 forces");
}

TEST(UrdfTools, BadInputIsRefusedWithItsReason) {
  using test::expect_msg;
  const fs::path dir = temp_dir("bad");
  const std::string ball = "<link name=\"a\"><collision><geometry><sphere radius=\"0.1\"/></geometry></collision></link>";
  expect_msg([] { tools_from_urdf("<robot name=\"r\"><link name=\"a\">"); }, "URDF could not be parsed: Error reading Element value");
  expect_msg([] { tools_from_urdf("<robot name=\"r\"></robot>"); }, "URDF could not be parsed: No link elements found");
  expect_msg([&] { tools_from_urdf(robot(ball), {"a", "b"}); }, "has no link 'b'");
  expect_msg([&] { tools_from_urdf(robot(ball), {"a", "a"}); }, "link 'a' is requested twice");
  const std::string with_empty = robot(ball + "<link name=\"e\"/><joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"e\"/></joint>");
  expect_msg([&] { tools_from_urdf(with_empty, {"e"}); }, "link 'e' has no collision geometry");
  expect_msg([] { tools_from_urdf(robot("<link name=\"e\"/>")); }, "has no link with collision geometry");
  expect_msg([&] { tools_from_urdf_file((dir / "none.urdf").string()); }, "cannot read URDF file");
  // meshes
  expect_msg([&] { tools_from_urdf(mesh_link((dir / "missing.stl").string())); }, "mesh file not found");
  write(dir / "junk.stl", "this is not a mesh\n");
  expect_msg([&] { tools_from_urdf(mesh_link((dir / "junk.stl").string())); }, "mesh file unreadable");
  expect_msg([] { tools_from_urdf(mesh_link("package://probes/tip.stl")); }, "no PathResolver given");
  expect_msg([] { tools_from_urdf(mesh_link("package://probes/tip.stl"), {}, [](const std::string&) { return std::string(); }); },
             "could not resolve mesh URI 'package://probes/tip.stl'");
  write(dir / "cube.obj", kCubeObj);
  const std::string cube = (dir / "cube.obj").string();
  expect_msg([&] { tools_from_urdf(mesh_link(cube, "1 0 1")); }, "mesh scale must be positive");
  expect_msg([&] { tools_from_urdf(mesh_link(cube, "1 -2 1")); }, "mesh scale must be positive");
  write(dir / "flat.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n");
  expect_msg([&] { tools_from_urdf(mesh_link((dir / "flat.obj").string())); }, "is flat or degenerate");
  // sizes
  auto geom = [](const std::string& g, const std::string& origin = "") {
    return robot("<link name=\"a\"><collision>" + origin + "<geometry>" + g + "</geometry></collision></link>");
  };
  expect_msg([&] { tools_from_urdf(geom("<box size=\"0.1 -0.1 0.1\"/>")); }, "box size must be positive");
  expect_msg([&] { tools_from_urdf(geom("<box size=\"0.1 0 0.1\"/>")); }, "box size must be positive");
  expect_msg([&] { tools_from_urdf(geom("<sphere radius=\"0\"/>")); }, "sphere radius must be positive");
  expect_msg([&] { tools_from_urdf(geom("<cylinder radius=\"0.1\" length=\"-1\"/>")); }, "cylinder length must be positive");
  expect_msg([&] { tools_from_urdf(geom("<cylinder radius=\"-0.1\" length=\"1\"/>")); }, "cylinder radius must be positive");
  // NaN (and other elements urdfdom drops with an error instead of failing the parse)
  const std::string dropped = "URDF has elements urdfdom could not parse (it would drop them): ";
  expect_msg([&] { tools_from_urdf(geom("<sphere radius=\"nan\"/>")); }, dropped + "radius [nan] is not a valid float");
  expect_msg([&] { tools_from_urdf(geom("<box size=\"0.1 nan 0.1\"/>")); }, "[nan]");
  expect_msg([&] { tools_from_urdf(geom("<sphere radius=\"0.1\"/>", "<origin xyz=\"nan 0 0\"/>")); }, "[nan]");
  expect_msg([&] { tools_from_urdf(mesh_link(cube, "1 nan 1")); }, "[nan]");
  expect_msg([&] { tools_from_urdf(geom("<capsule radius=\"0.1\" length=\"0.2\"/>")); }, dropped + "Unknown geometry type 'capsule'");
  UrdfToolOptions opt;
  opt.max_hulls = 0;
  expect_msg([&] { tools_from_urdf(robot(ball), {}, {}, opt); }, "max_hulls must be at least 1");
  fs::remove_all(dir);
}

TEST(UrdfTools, TwoPartLinkPressingTheNoduleCarriesTheObjectsReaction) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const double L = m.length_scale_m, r = 0.008, depth = 0.003;
  const double z_top = L * m.mesh.vertices.row(2).maxCoeff();
  // two balls side by side, 0.006 m either side of the link origin along its x
  ToolLink probe = tools_from_urdf(robot(R"(<link name="probe">
      <collision><origin xyz="0.006 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>
      <collision><origin xyz="-0.006 0 0"/><geometry><sphere radius="0.008"/></geometry></collision></link>)")).at(0);
  const Eigen::Isometry3d link = pose(Eigen::Vector3d(0.001, 0.002, z_top + r - depth), Eigen::Vector3d(0, 0, 0.7));
  set_link_pose(probe, link);
  std::vector<RigidTool> shapes;
  for (const ToolPart& p : probe.parts) shapes.push_back(p.shape);
  CapacitanceSolver cma(f.model, 1e4);
  ContactOptions opt;
  opt.max_passes = 20;
  const ContactResult res = solve_unilateral_contact(cma, shapes, opt);
  EXPECT_TRUE(res.converged);
  ASSERT_EQ(std::set<int>(res.tool_of_vertex.begin(), res.tool_of_vertex.end()).size(), 2u) << "both balls touch";
  Eigen::Vector3d F, T;
  link_wrench(probe, res.tool_force, res.tool_torque, F, T);
  // the link carries the object's reaction: -force, and about the link origin o, -(torque - o x force)
  const Eigen::Vector3d o = link.translation();
  const Eigen::Vector3d T_obj = -(res.solution.torque - o.cross(res.solution.force));
  EXPECT_LT((link.linear() * F + res.solution.force).norm(), 1e-10 * res.solution.force.norm());
  EXPECT_LT((link.linear() * T - T_obj).norm(), 1e-10 * T_obj.norm() + 1e-15);
  EXPECT_GT(F.z(), 0) << "the object pushes the probe up";
}
