#include "deformable_gf/contact/unilateral_contact.h"

#include <algorithm>
#include <map>
#include <stdexcept>

namespace deformable_gf {
namespace {

// Deepest-penetrated tool of a point (Bullet GJK/EPA per tool), or -1.
int penetrated_tool(const std::vector<RigidTool>& tools, const Eigen::Vector3d& x, double tol) {
  int best = -1;
  double depth = -tol;
  for (size_t t = 0; t < tools.size(); ++t) {
    const double d = tools[t].query(x).signed_distance;
    if (d < depth) {
      depth = d;
      best = static_cast<int>(t);
    }
  }
  return best;
}

// Vertices near any tool (Bullet's AABB tree), sorted and unique.
std::vector<int> near_tools(const VertexBroadphase& bp, const std::vector<Eigen::Vector3d>& lo,
                            const std::vector<Eigen::Vector3d>& hi, double margin) {
  std::vector<int> v;
  for (size_t t = 0; t < lo.size(); ++t) bp.query(lo[t], hi[t], margin, v);
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

}  // namespace

ContactResult solve_unilateral_contact(CapacitanceSolver& solver, const std::vector<RigidTool>& tools,
                                       const ContactOptions& opt, const std::vector<int>& warm_start) {
  if (opt.max_passes < 1) throw std::invalid_argument("contact needs max_passes >= 1");
  const GFModel& m = solver.model();
  const double L = m.length_scale_m;
  std::vector<Eigen::Vector3d> lo(tools.size()), hi(tools.size());
  for (size_t t = 0; t < tools.size(); ++t) tools[t].bounds(lo[t], hi[t]);
  auto rest = [&](int v) { return Eigen::Vector3d(L * m.mesh.vertices.col(v)); };
  if (!opt.allowed.empty() && opt.allowed.size() != static_cast<size_t>(m.num_vertices()))
    throw std::invalid_argument("contact: 'allowed' has " + std::to_string(opt.allowed.size()) +
                                " entries for " + std::to_string(m.num_vertices()) + " vertices");
  auto eligible = [&](int v) { return opt.allowed.empty() || opt.allowed[v]; };
  if (opt.broadphase && opt.broadphase->num_vertices() != m.num_vertices())
    throw std::invalid_argument("contact: the broadphase was built for another model");
  const std::shared_ptr<const VertexBroadphase> bp =
      opt.broadphase ? opt.broadphase : std::make_shared<const VertexBroadphase>(m);

  // active set: vertex -> tool
  std::map<int, int> active;
  for (int v : near_tools(*bp, lo, hi, 0.0)) {
    if (!eligible(v)) continue;
    const int t = penetrated_tool(tools, rest(v), opt.penetration_tolerance);
    if (t >= 0) active[v] = t;
  }
  for (int v : warm_start)
    if (m.is_free(v) && eligible(v) && !active.count(v)) {
      const int t = penetrated_tool(tools, rest(v), -1e30);  // nearest tool, any distance
      if (t >= 0) active[v] = t;
    }

  ContactResult res;
  for (res.passes = 1; res.passes <= opt.max_passes; ++res.passes) {
    std::vector<int> S;
    Eigen::Matrix3Xd targets(3, active.size()), normals(3, active.size()), dirs(3, active.size());
    for (const auto& [v, t] : active) {
      const ToolQuery q = tools[t].query(rest(v));
      targets.col(S.size()) = q.surface_point - rest(v);
      normals.col(S.size()) = q.normal;  // pushing direction, for the release test
      dirs.col(S.size()) = opt.object_normals ? Eigen::Vector3d(bp->rest_normals().col(v)) : q.normal;
      S.push_back(v);
    }
    if (opt.mode == ContactMode::Sticking) {
      solver.set_constraints(S);
      res.solution = solver.solve(targets);
    } else {
      Eigen::VectorXd delta(S.size());
      for (size_t i = 0; i < S.size(); ++i) delta(i) = dirs.col(i).dot(targets.col(i));
      solver.set_constraints({}, S, dirs);
      res.solution = solver.solve(Eigen::Matrix3Xd(3, 0), delta, {}, Eigen::Matrix3Xd(3, 0));
    }
    // release vertices the tool would pull (force on the object against the tool normal),
    // add free vertices whose deformed position penetrates a tool
    std::map<int, int> next;
    for (size_t i = 0; i < S.size(); ++i)
      if (res.solution.nodal_forces.col(i).dot(normals.col(i)) >= 0) next[S[i]] = active[S[i]];
    // Only vertices near a tool can end up inside it: the deformation is evaluated for
    // those alone (selective evaluation, eq. 2.39), within the tools' bounds grown by
    // twice the largest prescribed displacement (the surface moves no further than the
    // contact pushes it, with a safety factor).
    double reach = opt.penetration_tolerance;
    for (Eigen::Index i = 0; i < targets.cols(); ++i) reach = std::max(reach, 2.0 * targets.col(i).norm());
    std::vector<int> near;
    for (int v : near_tools(*bp, lo, hi, reach))
      if (!active.count(v) && eligible(v)) near.push_back(v);
    const Eigen::Matrix3Xd u = solver.displacements(res.solution, near);
    for (size_t k = 0; k < near.size(); ++k) {
      const int t = penetrated_tool(tools, rest(near[k]) + u.col(k), opt.penetration_tolerance);
      if (t >= 0) next[near[k]] = t;
    }
    res.converged = next == active;
    if (res.converged || res.passes == opt.max_passes) break;  // `active` matches the solution
    active = std::move(next);
  }
  res.vertices = res.solution.constrained;
  res.tool_force.assign(tools.size(), Eigen::Vector3d::Zero());
  res.tool_torque.assign(tools.size(), Eigen::Vector3d::Zero());
  for (size_t i = 0; i < res.vertices.size(); ++i) {
    const int t = active.count(res.vertices[i]) ? active[res.vertices[i]] : -1;
    res.tool_of_vertex.push_back(t);
    if (t < 0) continue;
    // reaction on the tool, in the tool frame, about its origin
    const Eigen::Matrix3d Rt = tools[t].pose().linear().transpose();
    const Eigen::Vector3d f = -res.solution.nodal_forces.col(i);
    res.tool_force[t] += Rt * f;
    res.tool_torque[t] += Rt * (rest(res.vertices[i]) - tools[t].pose().translation()).cross(f);
  }
  return res;
}

}  // namespace deformable_gf
