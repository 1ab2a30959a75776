#include "deformable_gf/multizone/union_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "multizone_checks.h"

namespace deformable_gf {

using namespace multizone_detail;

namespace {

// Every zone vertex as one node (node_id[k] + v), merged over the seam pairs between
// elastic zones and over coincident vertices both zones' supports hold (find_seam leaves
// those out of the seam, but they are one point of the union all the same).
std::vector<int> merged_nodes(const MultizoneSolver& s, const std::vector<int>& node_id, std::vector<char>& held_pair) {
  const std::vector<Zone>& zones = s.zones();
  std::vector<int> parent(node_id.back());
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  held_pair.assign(parent.size(), 0);
  auto unite = [&](int a, int b) {
    const int ra = find_root(parent, a), rb = find_root(parent, b);
    parent[std::max(ra, rb)] = std::min(ra, rb);
  };
  for (const Seam& sm : s.seams()) {
    if (is_rigid(zones[sm.zone_a]) || is_rigid(zones[sm.zone_b])) continue;
    for (size_t j = 0; j < sm.vertices_a.size(); ++j) {
      const int a = node_id[sm.zone_a] + sm.vertices_a[j], b = node_id[sm.zone_b] + sm.vertices_b[j];
      unite(a, b);
      if (sm.kind == SeamKind::Held) held_pair[a] = held_pair[b] = 1;
    }
    const Zone &za = zones[sm.zone_a], &zb = zones[sm.zone_b];
    const double tol = 1e-9 * std::max(za.model->length_scale_m, zb.model->length_scale_m);
    for (int va : za.model->fixed)
      for (int vb : zb.model->fixed)
        if ((zone_point(za, za.pose, va) - zone_point(zb, zb.pose, vb)).norm() <= tol)
          unite(node_id[sm.zone_a] + va, node_id[sm.zone_b] + vb);
  }
  for (size_t i = 0; i < parent.size(); ++i) {
    const int r = find_root(parent, static_cast<int>(i));
    held_pair[r] = held_pair[r] || held_pair[i];
  }
  return parent;
}

}  // namespace

UnionModel build_union_model(const MultizoneSolver& solver, double G) {
  if (!(std::isfinite(G) && G > 0))
    throw std::invalid_argument("build_union_model: the reference shear modulus must be positive and finite, got " +
                                std::to_string(G));
  MultizoneSolver s = solver;
  const std::vector<Zone>& zones = s.zones();
  const int nz = static_cast<int>(zones.size());
  s.set_constraints(std::vector<std::vector<int>>(nz));
  const MultizoneSolution rest = s.solve({});  // the gaps' deformation at the current poses

  std::vector<int> node_id(nz + 1, 0);
  for (int k = 0; k < nz; ++k) node_id[k + 1] = node_id[k] + (is_rigid(zones[k]) ? 0 : zone_points(zones[k]));
  std::vector<char> held_pair;
  std::vector<int> parent = merged_nodes(s, node_id, held_pair);
  auto root = [&](int k, int v) { return find_root(parent, node_id[k] + v); };

  // Faces by their corners: a triangle two zones share is a seam cap, inside. A corner is
  // its merged node, or, for a vertex on no seam pair, its position (surface_only_seam
  // leaves a cap's interior unbonded: its two copies coincide but are not merged).
  std::vector<int> group_size(parent.size(), 0);
  for (size_t i = 0; i < parent.size(); ++i) ++group_size[find_root(parent, static_cast<int>(i))];
  std::map<std::array<long long, 3>, int> point_id;  // position on a 1e-9 L grid -> id beyond the nodes
  auto corner = [&](int k, int v) {
    const int r = root(k, v);
    if (group_size[r] > 1) return r;
    const Eigen::Vector3d x = zone_point(zones[k], zones[k].pose, v) / (1e-9 * zones[k].model->length_scale_m);
    return static_cast<int>(parent.size()) +
           point_id.emplace(std::array<long long, 3>{std::llround(x.x()), std::llround(x.y()), std::llround(x.z())},
                            static_cast<int>(point_id.size()))
               .first->second;
  };
  auto face_key = [&](int k, int f) {
    const Eigen::Matrix3Xi& F = zones[k].model->mesh.faces;
    std::array<int, 3> c = {corner(k, F(0, f)), corner(k, F(1, f)), corner(k, F(2, f))};
    std::sort(c.begin(), c.end());
    return c;
  };
  std::map<std::array<int, 3>, std::vector<int>> owners;  // sorted corners -> zones
  for (int k = 0; k < nz; ++k)
    if (!is_rigid(zones[k]))
      for (int f = 0; f < zones[k].model->mesh.num_faces(); ++f) owners[face_key(k, f)].push_back(k);
  UnionModel u;
  u.shear_modulus_pa = G;
  u.union_vertex.resize(nz);
  std::vector<int> id_of_root(parent.size(), -1);
  std::vector<std::array<int, 3>> faces;
  double L = 0;
  for (int k = 0; k < nz; ++k) {
    if (is_rigid(zones[k])) continue;
    const GFModel& m = *zones[k].model;
    if (L == 0) L = m.length_scale_m;
    u.union_vertex[k].assign(m.num_vertices(), -1);
    for (int f = 0; f < m.mesh.num_faces(); ++f) {
      std::array<int, 3> c = {root(k, m.mesh.faces(0, f)), root(k, m.mesh.faces(1, f)), root(k, m.mesh.faces(2, f))};
      const std::vector<int>& o = owners[face_key(k, f)];
      if (std::any_of(o.begin(), o.end(), [&](int z) { return z != k; })) continue;
      for (int& r : c) {
        if (id_of_root[r] < 0) {
          id_of_root[r] = static_cast<int>(u.sources.size());
          u.sources.emplace_back();
        }
        r = id_of_root[r];
      }
      faces.push_back(c);
    }
  }
  for (int k = 0; k < nz; ++k)
    for (int v = 0; v < static_cast<int>(u.union_vertex[k].size()); ++v) {
      const int id = id_of_root[root(k, v)];
      u.union_vertex[k][v] = id;
      if (id >= 0) u.sources[id].push_back({k, v});
    }
  const int n = static_cast<int>(u.sources.size());

  GFModel d;
  d.length_scale_m = L;
  d.mesh.vertices.resize(3, n);
  d.mesh.faces.resize(3, faces.size());
  for (size_t f = 0; f < faces.size(); ++f) d.mesh.faces.col(f) << faces[f][0], faces[f][1], faces[f][2];
  u.base_displacement.resize(3, n);
  std::vector<char> fixed(n, 0), column(n, 0);
  std::vector<std::pair<int, int>> load_at(n, {-1, -1});
  bool reciprocal = true;
  for (int i = 0; i < n; ++i) {
    const auto [k, v] = u.sources[i][0];
    const Zone& z = zones[k];
    u.base_displacement.col(i) = rest.zones[k].displacements.col(v);
    d.mesh.vertices.col(i) = (zone_point(z, z.pose, v) + u.base_displacement.col(i)) / L;
    const bool held = held_pair[root(k, v)];
    fixed[i] = !held && !z.model->is_free(v);
    for (const auto& [zk, zv] : u.sources[i])
      if (!fixed[i] && !held && load_at[i].first < 0 && zones[zk].model->has_column(zv)) load_at[i] = {zk, zv};
    column[i] = load_at[i].first >= 0;
  }
  for (int k = 0; k < nz; ++k) reciprocal = reciprocal && (is_rigid(zones[k]) || zones[k].model->reciprocal_gf);
  d.areas = vertex_areas(d.mesh);
  for (int i = 0; i < n; ++i) (fixed[i] ? d.fixed : d.free).push_back(i);
  std::vector<int> col_pos;  // positions in `free` with a column
  for (size_t f = 0; f < d.free.size(); ++f)
    if (column[d.free[f]]) col_pos.push_back(static_cast<int>(f)), d.columns.push_back(d.free[f]);
  if (col_pos.empty()) throw std::invalid_argument("build_union_model: no vertex of the union can be loaded");
  if (d.columns.size() == d.free.size()) d.columns.clear();

  // All columns at once: three loads per column vertex, read at every free union vertex
  // (its first source's displacement) and every fixed one (the reactions at all its
  // sources, summed).
  const Eigen::Index np = static_cast<Eigen::Index>(d.free.size()), nf = static_cast<Eigen::Index>(d.fixed.size());
  std::vector<int> load_zone, load_vertex;
  Eigen::Matrix3Xd forces(3, 3 * col_pos.size());
  for (size_t c = 0; c < col_pos.size(); ++c) {
    const int j = d.free[col_pos[c]];
    for (int e = 0; e < 3; ++e) {
      load_zone.push_back(load_at[j].first);
      load_vertex.push_back(load_at[j].second);
      forces.col(3 * c + e) = Eigen::Vector3d::Unit(e) * (G * L * L * d.areas(j));  // a unit nondimensional traction
    }
  }
  std::vector<MultizoneSolver::ResponsePoint> at;
  std::vector<Eigen::Index> row;  // per point: the scalar row of pp (free) or up (fixed, offset by 3 np)
  for (Eigen::Index f = 0; f < np; ++f) {
    const auto [k, v] = u.sources[d.free[f]][0];
    at.push_back({k, v, false});
    row.push_back(3 * f);
  }
  for (Eigen::Index f = 0; f < nf; ++f)
    for (const auto& [k, v] : u.sources[d.fixed[f]]) {
      at.push_back({k, v, true});
      row.push_back(3 * (np + f));
    }
  const Eigen::MatrixXd R = s.responses(load_zone, load_vertex, forces, at);
  Eigen::MatrixXd pp = Eigen::MatrixXd::Zero(3 * np, forces.cols()), up = Eigen::MatrixXd::Zero(3 * nf, forces.cols());
  for (size_t i = 0; i < at.size(); ++i) {
    if (row[i] < 3 * np) {
      pp.middleRows<3>(row[i]) = R.middleRows<3>(3 * i) / L;
    } else {
      const Eigen::Index f = row[i] / 3 - np;
      up.middleRows<3>(3 * f) += R.middleRows<3>(3 * i) / (G * L * L * d.areas(d.fixed[f]));
    }
  }
  if (d.columns.empty()) {
    d.xi_pp = GFMatrix(std::move(pp));
    d.xi_up = GFMatrix(std::move(up));
  } else {
    const std::vector<Eigen::Index> cols = scalar_indices(col_pos);
    d.xi_pp = GFMatrix::with_columns(std::move(pp), cols, 3 * np);
    d.xi_up = GFMatrix::with_columns(std::move(up), cols, 3 * np);
  }
  d.poisson_ratio = zones[u.sources[0][0].first].model->poisson_ratio;
  d.reciprocal_gf = reciprocal;
  d.provenance.method = "multizone";
  d.provenance.mesh_hash = mesh_hash(d.mesh, d.fixed);
  d.provenance.tool_version = tool_version();
  for (int k = 0; k < nz; ++k) d.provenance.source += (k ? ", " : "") + zone_label(zones[k], k);
  d.provenance.details = "union of " + std::to_string(nz) + " zones and " + std::to_string(s.seams().size()) +
                         " seams, GFs in units of G = " + std::to_string(G) + " Pa";
  u.model = share_model(std::move(d));
  return u;
}

std::vector<ZoneLoad> union_loads(const UnionModel& u, const MultizoneSolver& solver, const std::vector<int>& vertices,
                                  const Eigen::Matrix3Xd& forces) {
  if (forces.cols() != static_cast<Eigen::Index>(vertices.size()))
    throw std::invalid_argument("union_loads: " + std::to_string(forces.cols()) + " forces for " +
                                std::to_string(vertices.size()) + " vertices");
  std::vector<ZoneLoad> loads(solver.zones().size());
  std::vector<std::vector<Eigen::Vector3d>> t(loads.size());
  for (size_t i = 0; i < vertices.size(); ++i) {
    const int j = vertices[i];
    if (j < 0 || j >= u.model->num_vertices() || !u.model->has_column(j))
      throw std::invalid_argument("union_loads: union vertex " + std::to_string(j) + " is out of range or has no column");
    int k = -1, v = -1;
    for (const auto& [zk, zv] : u.sources[j])
      if (k < 0 && solver.zones()[zk].model->has_column(zv)) k = zk, v = zv;
    const GFModel& m = *solver.zones()[k].model;
    auto& ids = loads[k].traction_ids;
    const auto at = std::find(ids.begin(), ids.end(), v);
    const Eigen::Vector3d p = forces.col(i) / (m.areas(v) * m.length_scale_m * m.length_scale_m);
    if (at != ids.end()) {
      t[k][at - ids.begin()] += p;
    } else {
      ids.push_back(v);
      t[k].push_back(p);
    }
  }
  for (size_t k = 0; k < loads.size(); ++k) {
    loads[k].tractions.resize(3, t[k].size());
    for (size_t i = 0; i < t[k].size(); ++i) loads[k].tractions.col(i) = t[k][i];
  }
  return loads;
}

}  // namespace deformable_gf
