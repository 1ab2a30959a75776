#include "deformable_gf/contact/unilateral_contact.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace deformable_gf {
namespace {

// A vertex whose gap was tested: its tool (the one with the smallest gap), the gap along
// its rest normal, and whether it is in the active set. Sticking mode: a vertex that
// pulls while stuck slides (normal constraint only) from then on in this call; with
// the tangential constraints of stuck vertices the problem is no longer an LCP in the
// normal forces and stick/release alone can cycle. A stuck vertex is held at its gap
// along the normal plus the tangential displacement it had when it came into contact.
struct Candidate {
  int vertex = -1, tool = -1;
  double gap = 0;
  bool active = false;
  bool slides = false;
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();  // sticking: tangential displacement held
  Eigen::Vector3d seen = Eigen::Vector3d::Zero();    // inactive: displacement in the last pass
};

// Vertices near any tool (Bullet's AABB tree), sorted and unique.
std::vector<int> near_tools(const VertexBroadphase& bp, const std::vector<Eigen::Vector3d>& lo,
                            const std::vector<Eigen::Vector3d>& hi, double margin) {
  std::vector<int> v;
  for (size_t t = 0; t < lo.size(); ++t) bp.query(lo[t], hi[t], margin, v);
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

// The smallest gap of `x` along `n` over the tools (within max_gap), or no candidate.
bool smallest_gap(const std::vector<RigidTool>& tools, const Eigen::Vector3d& x, const Eigen::Vector3d& n,
                  double max_gap, Candidate& c) {
  c.tool = -1;
  for (size_t t = 0; t < tools.size(); ++t) {
    const std::optional<double> g = tools[t].gap_along(x, n, max_gap);
    if (g && (c.tool < 0 || *g < c.gap)) {
      c.gap = *g;
      c.tool = static_cast<int>(t);
    }
  }
  return c.tool >= 0;
}

}  // namespace

ContactResult solve_unilateral_contact(CapacitanceSolver& solver, const std::vector<RigidTool>& tools,
                                       const ContactOptions& opt, const std::vector<int>& warm_start,
                                       const std::vector<Eigen::Vector3d>& warm_tangential) {
  if (opt.max_passes < 1) throw std::invalid_argument("contact needs max_passes >= 1");
  if (!warm_tangential.empty() && warm_tangential.size() != warm_start.size())
    throw std::invalid_argument("contact: " + std::to_string(warm_tangential.size()) + " warm tangential displacements for " +
                                std::to_string(warm_start.size()) + " warm-start vertices");
  const bool sticking = opt.mode == ContactMode::Sticking;
  const GFModel& m = solver.model();
  const double L = m.length_scale_m;
  if (!opt.allowed.empty() && opt.allowed.size() != static_cast<size_t>(m.num_vertices()))
    throw std::invalid_argument("contact: 'allowed' has " + std::to_string(opt.allowed.size()) +
                                " entries for " + std::to_string(m.num_vertices()) + " vertices");
  if (opt.broadphase && opt.broadphase->num_vertices() != m.num_vertices())
    throw std::invalid_argument("contact: the broadphase was built for another model");
  const std::shared_ptr<const VertexBroadphase> bp =
      opt.broadphase ? opt.broadphase : std::make_shared<const VertexBroadphase>(m);
  auto eligible = [&](int v) { return m.has_column(v) && (opt.allowed.empty() || opt.allowed[v]); };
  auto rest = [&](int v) { return Eigen::Vector3d(L * m.mesh.vertices.col(v)); };
  auto normal = [&](int v) { return Eigen::Vector3d(bp->rest_normals().col(v)); };
  std::vector<Eigen::Vector3d> lo(tools.size()), hi(tools.size());
  for (size_t t = 0; t < tools.size(); ++t) tools[t].bounds(lo[t], hi[t]);
  const double tol = opt.penetration_tolerance;

  // Candidates: vertices inside a tool, and those whose gap is below twice the deepest
  // penetration (the surface near a contact moves by about that much, no further).
  std::vector<Candidate> inside;  // sorted by vertex: their gaps are final (< 0 beats any other tool's)
  double deepest = 0;
  for (int v : near_tools(*bp, lo, hi, 0.0)) {
    Candidate c;
    c.vertex = v;
    if (eligible(v) && smallest_gap(tools, rest(v), normal(v), 0.0, c) && c.gap < 0) {
      deepest = std::max(deepest, -c.gap);
      inside.push_back(c);
    }
  }
  const double reach = 2 * deepest + tol;
  std::vector<std::pair<int, Eigen::Vector3d>> warm;  // sorted by vertex
  for (size_t k = 0; k < warm_start.size(); ++k)
    warm.emplace_back(warm_start[k], warm_tangential.empty() ? Eigen::Vector3d::Zero() : warm_tangential[k]);
  std::sort(warm.begin(), warm.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Candidate> cand;
  auto in = inside.begin();
  for (int v : near_tools(*bp, lo, hi, reach)) {
    while (in != inside.end() && in->vertex < v) ++in;
    Candidate c;
    c.vertex = v;
    if (in != inside.end() && in->vertex == v) c = *in;
    else if (!eligible(v) || !smallest_gap(tools, rest(v), normal(v), reach, c)) continue;
    const auto w = std::lower_bound(warm.begin(), warm.end(), v, [](const auto& a, int b) { return a.first < b; });
    const bool was = w != warm.end() && w->first == v;
    // sticking: a vertex inside the tool but not in the last contact set is activated by
    // the pivoting, from the displacement it has now, so that it sticks where it touched
    c.active = was || (!sticking && c.gap < -tol);
    if (was && sticking) c.anchor = w->second - normal(v).dot(w->second) * normal(v);
    cand.push_back(c);
  }

  ContactResult res;
  res.candidates = static_cast<int>(cand.size());
  size_t best = std::numeric_limits<size_t>::max();
  int stalled = 0;
  std::vector<size_t> active_idx, inactive_idx, bad;
  for (res.passes = 1;; ++res.passes) {
    active_idx.clear();
    inactive_idx.clear();
    for (size_t i = 0; i < cand.size(); ++i) (cand[i].active ? active_idx : inactive_idx).push_back(i);
    // stuck vertices first, then sliding ones: the solution's order (S, then S_normal)
    std::stable_partition(active_idx.begin(), active_idx.end(),
                          [&](size_t i) { return opt.mode == ContactMode::Sticking && !cand[i].slides; });
    std::vector<int> S, S_stick, S_slide;
    Eigen::Matrix3Xd dirs(3, active_idx.size());
    for (size_t k = 0; k < active_idx.size(); ++k) {
      const Candidate& c = cand[active_idx[k]];
      S.push_back(c.vertex);
      dirs.col(k) = normal(c.vertex);
      (opt.mode == ContactMode::Sticking && !c.slides ? S_stick : S_slide).push_back(c.vertex);
    }
    const size_t ns = S_stick.size();
    Eigen::Matrix3Xd target(3, ns), slide_dirs(3, S_slide.size());
    Eigen::VectorXd delta(S_slide.size());
    for (size_t k = 0; k < S.size(); ++k) {
      const double g = cand[active_idx[k]].gap;
      if (k < ns) target.col(k) = g * dirs.col(k) + cand[active_idx[k]].anchor;
      else {
        slide_dirs.col(k - ns) = dirs.col(k);
        delta(k - ns) = g;
      }
    }
    solver.set_constraints(S_stick, S_slide, slide_dirs);
    res.solution = solver.solve(target, delta, {}, Eigen::Matrix3Xd(3, 0));
    // Complementarity: an active vertex must push (lambda = -n.f >= 0), an inactive one
    // must stay out of its tool (w = delta - n.u >= 0), to tolerances.
    double fmax = 0;
    for (size_t k = 0; k < S.size(); ++k) fmax = std::max(fmax, std::abs(res.solution.nodal_forces.col(k).dot(dirs.col(k))));
    const double ftol = 1e-9 * fmax;
    bad.clear();
    for (size_t k = 0; k < S.size(); ++k)
      if (-res.solution.nodal_forces.col(k).dot(dirs.col(k)) < -ftol) bad.push_back(active_idx[k]);
    std::vector<int> D;
    for (size_t i : inactive_idx) D.push_back(cand[i].vertex);
    const Eigen::Matrix3Xd u = solver.displacements(res.solution, D);
    for (size_t k = 0; k < D.size(); ++k) {
      cand[inactive_idx[k]].seen = u.col(k);
      if (cand[inactive_idx[k]].gap - normal(D[k]).dot(u.col(k)) < -tol) bad.push_back(inactive_idx[k]);
    }
    res.infeasible = static_cast<int>(bad.size());
    res.converged = bad.empty();
    if (res.converged || res.passes >= opt.max_passes) break;
    // Judice-Pires: block pivots while they make progress, then Murty's least index.
    if (bad.size() < best) {
      best = bad.size();
      stalled = 0;
    } else {
      ++stalled;
    }
    auto pivot = [&](size_t i) {
      Candidate& c = cand[i];
      if (c.active && sticking && !c.slides) {
        c.slides = true;  // stuck and pulling: slide
      } else {
        c.active = !c.active;
        if (c.active && sticking) {  // sticks where it is now
          const Eigen::Vector3d n = normal(c.vertex);
          c.anchor = c.seen - n.dot(c.seen) * n;
        }
      }
    };
    if (stalled < 3) {
      for (size_t i : bad) pivot(i);
    } else {
      pivot(*std::min_element(bad.begin(), bad.end(), [&](size_t a, size_t b) { return cand[a].vertex < cand[b].vertex; }));
    }
  }

  res.vertices = res.solution.constrained;
  // the deepest vertex inside a tool, in contact or not: a solution may leave the deepest
  // one out of contact (its neighbours carry it clear), and a depth limit must still see it
  for (const Candidate& c : cand) res.max_depth = std::max(res.max_depth, -c.gap);
  if (sticking) {  // a sliding vertex sticks next frame where it slid to
    const Eigen::Matrix3Xd u = solver.displacements(res.solution, res.vertices);
    for (size_t k = 0; k < active_idx.size(); ++k) {
      Candidate& c = cand[active_idx[k]];
      const Eigen::Vector3d n = normal(c.vertex);
      if (c.slides) c.anchor = u.col(k) - n.dot(u.col(k)) * n;
    }
  }
  res.tool_force.assign(tools.size(), Eigen::Vector3d::Zero());
  res.tool_torque.assign(tools.size(), Eigen::Vector3d::Zero());
  for (size_t k = 0; k < active_idx.size(); ++k) {
    const Candidate& c = cand[active_idx[k]];
    res.tool_of_vertex.push_back(c.tool);
    res.gaps.push_back(c.gap);
    res.sliding.push_back(opt.mode == ContactMode::Frictionless || c.slides);
    res.stuck_tangential.push_back(c.anchor);
    // reaction on the tool, in the tool frame, about its origin
    const Eigen::Matrix3d Rt = tools[c.tool].pose().linear().transpose();
    const Eigen::Vector3d f = -res.solution.nodal_forces.col(k);
    res.tool_force[c.tool] += Rt * f;
    res.tool_torque[c.tool] += Rt * (rest(c.vertex) - tools[c.tool].pose().translation()).cross(f);
  }
  return res;
}

}  // namespace deformable_gf
