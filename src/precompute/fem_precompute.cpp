#include "deformable_gf/precompute/fem_precompute.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <sstream>
#include <stdexcept>

#include "deformable_gf/precompute/free_dof_solver.h"
#include "deformable_gf/precompute/linear_elasticity.h"
#include "deformable_gf/precompute/column_plan.h"
#include "deformable_gf/precompute/hierarchical_columns.h"
#include "deformable_gf/precompute/quadratic_tet.h"
#include "deformable_gf/precompute/rbvp_setup.h"

namespace deformable_gf {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

const char* element_order_name(ElementOrder order) { return order == ElementOrder::Quadratic ? "quadratic" : "linear"; }

InteriorSizing parse_interior_sizing(const std::string& name) {
  if (name == "default") return InteriorSizing::Default;
  if (name == "uniform") return InteriorSizing::Uniform;
  if (name == "graded") return InteriorSizing::Graded;
  throw std::invalid_argument("interior sizing must be default, uniform or graded, got '" + name + "'");
}

InteriorSizing resolve_interior_sizing(InteriorSizing asked, int surface_vertices, int free_vertices, int contactable) {
  if (asked != InteriorSizing::Default) return asked;
  const bool large = surface_vertices >= kGradedDefaultVertices;
  const bool few = contactable > 0 && 4L * contactable <= free_vertices;
  return large && few ? InteriorSizing::Graded : InteriorSizing::Uniform;
}

ElementOrder parse_element_order(const std::string& name) {
  if (name == "linear") return ElementOrder::Linear;
  if (name == "quadratic") return ElementOrder::Quadratic;
  throw std::invalid_argument("element order must be linear or quadratic, got '" + name + "'");
}

std::string fem_discretisation(ElementOrder order) {
  return order == ElementOrder::Quadratic ? "quadratic tetrahedra (10-node)" : "linear tetrahedra";
}

std::string held_interior_details(const std::optional<RegionVolume>& volume) {
  return volume ? "; interior nodes held in " + volume->describe() : std::string();
}

std::string held_interior_warning(const RegionVolume& volume, int held_nodes) {
  if (held_nodes > 0) return {};
  return "no tetrahedral node lies inside the held region " + volume.describe() +
         " (it is thinner than the volume mesh there): its interior holds nothing, only its surface vertices are held";
}

double default_max_volume(const TriangleMesh& surface) {
  const double edge = mean_edge_length(surface);
  return edge * edge * edge / (6.0 * std::sqrt(2.0));
}

double default_max_volume(const TriangleMesh& surface, ElementOrder order) {
  return default_max_volume(surface) * (order == ElementOrder::Quadratic ? kQuadraticInteriorCoarsening : 1.0);
}

FemSetup prepare_fem(const TriangleMesh& surface_m, double nu, const TetOptions& tet,
                     FemReport* report, const std::vector<int>* fixed) {
  check_precompute_input(surface_m, nu);
  if (fixed) check_support_holds(surface_m, *fixed);
  FemSetup s;
  const TriangleMesh unit = unit_surface(surface_m, &s.length_scale_m);
  TetOptions tet_unit = tet;
  for (double& h : tet_unit.surface_sizes) h /= s.length_scale_m;
  if (tet.max_volume > 0) {
    tet_unit.max_volume = tet.max_volume / std::pow(s.length_scale_m, 3);
  } else if (tet.max_volume == 0 && tet.surface_sizes.empty()) {
    tet_unit.max_volume = default_max_volume(unit, tet.second_order ? ElementOrder::Quadratic : ElementOrder::Linear);
  }
  auto t0 = std::chrono::steady_clock::now();
  s.tets = tetrahedralize_surface(unit, tet_unit);
  if (report) report->mesh_seconds = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  s.K = s.tets.quadratic() ? assemble_quadratic_stiffness(s.tets, 1.0, nu) : assemble_stiffness(s.tets, 1.0, nu);
  if (report) {
    report->assemble_seconds = seconds_since(t0);
    report->tet_nodes = static_cast<int>(s.tets.nodes.cols());
    report->tets = static_cast<int>(s.tets.tets.cols());
  }
  s.areas = vertex_areas(unit);
  s.hat_loads = hat_traction_loads(s.tets, unit);
  return s;
}

GFModel precompute_fem(const TriangleMesh& surface_m, const std::vector<int>& fixed_in,
                       double nu, const FemOptions& opt, FemReport* report, FemSetup* setup_out) {
  const int n = surface_m.num_vertices();
  const std::vector<int> fixed = checked_fixed_set(fixed_in, n);
  if (opt.block_columns < 1) throw std::invalid_argument("block_columns must be >= 1");
  for (int v : opt.hold_interior_on)
    if (!std::binary_search(fixed.begin(), fixed.end(), v))
      throw std::invalid_argument("hold_interior_on: vertex " + std::to_string(v) + " is not a fixed vertex");

  FemReport local_report;
  FemReport& rep = report ? *report : local_report;
  TetOptions tet = opt.tet;
  tet.second_order = opt.element == ElementOrder::Quadratic;
  const int free_count = n - static_cast<int>(fixed.size());
  // an explicit volume bound asks for that density everywhere
  const InteriorSizing asked =
      opt.interior == InteriorSizing::Default && opt.tet.max_volume != 0 ? InteriorSizing::Uniform : opt.interior;
  const bool graded = resolve_interior_sizing(asked, n, free_count, static_cast<int>(opt.columns.vertices.size())) ==
                      InteriorSizing::Graded;
  if (graded && asked == InteriorSizing::Default)
    rep.interior_note = "interior graded from the contactable vertices (the default for " +
                       std::to_string(opt.columns.vertices.size()) + " of " + std::to_string(free_count) +
                       " free vertices on a surface this large; --interior uniform for the full model's mesh)";
  if (graded) {
    if (opt.columns.vertices.empty())
      throw std::invalid_argument("a graded interior grades away from the contactable vertices: give a contactable subset");
    tet.surface_sizes = graded_interior_sizes(surface_m, opt.columns.vertices);
  }
  FemSetup setup = prepare_fem(surface_m, nu, tet, &rep, &fixed);

  // the (snapped) unit surface TetGen meshed: its first n nodes
  TriangleMesh unit = surface_m;
  unit.vertices = setup.tets.nodes.leftCols(n);
  GFModel model = model_skeleton(unit, setup.length_scale_m, nu, fixed);
  ColumnPlan plan = opt.columns;
  // Hierarchical columns (3.83-3.84): the level-l vertices (of the contactable subset, if any).
  const HierarchicalColumns hier = plan_hierarchical_columns(model, plan, opt.hierarchy, opt.hierarchical_level);
  apply_columns(model, plan);

  const int N = static_cast<int>(setup.tets.nodes.cols());
  // held nodes: the fixed vertices and (quadratic) the midside nodes of their edges
  SupportNodes support = support_nodes(setup.tets, fixed);
  if (opt.hold_interior) {
    const double L = setup.length_scale_m;
    const auto inside = [&](const Eigen::Vector3d& x) { return opt.hold_interior->contains(L * x); };
    if (opt.hold_interior_on.empty()) {
      rep.held_interior_nodes = hold_nodes_inside(setup.tets, fixed, inside, support);
    } else {
      // spread over the subset, then renumber the spread into `fixed`
      std::vector<int> on = opt.hold_interior_on;
      std::sort(on.begin(), on.end());
      on.erase(std::unique(on.begin(), on.end()), on.end());
      const size_t first = support.nodes.size();
      rep.held_interior_nodes = hold_nodes_inside(setup.tets, on, inside, support);
      for (size_t h = first; h < support.spread.size(); ++h)
        for (auto& iw : support.spread[h])
          iw.first = static_cast<int>(std::lower_bound(fixed.begin(), fixed.end(), on[iw.first]) - fixed.begin());
    }
    const std::string warning = held_interior_warning(*opt.hold_interior, rep.held_interior_nodes);
    if (!warning.empty()) rep.warnings.push_back(warning);
  }
  std::vector<int> free_dofs, fixed_dofs, dof_to_free;
  partition_dofs(N, support.nodes, free_dofs, fixed_dofs, dof_to_free);

  // K_ff and K_uf (support rows), built in one pass over K.
  auto t0 = std::chrono::steady_clock::now();
  std::vector<int> dof_to_fixed(3 * N, -1);
  for (size_t i = 0; i < fixed_dofs.size(); ++i) dof_to_fixed[fixed_dofs[i]] = static_cast<int>(i);
  std::vector<Eigen::Triplet<double>> tff, tuf, tuu;
  for (int c = 0; c < setup.K.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(setup.K, c); it; ++it) {
      const int cf = dof_to_free[it.col()];
      if (cf < 0) {
        if (dof_to_fixed[it.row()] >= 0 && dof_to_fixed[it.col()] >= 0)
          tuu.emplace_back(dof_to_fixed[it.row()], dof_to_fixed[it.col()], it.value());
        continue;
      }
      if (dof_to_free[it.row()] >= 0) tff.emplace_back(dof_to_free[it.row()], cf, it.value());
      else tuf.emplace_back(dof_to_fixed[it.row()], cf, it.value());
    }
  const Eigen::Index nf = static_cast<Eigen::Index>(free_dofs.size());
  CholmodSparse Kff(nf, nf);
  Eigen::SparseMatrix<double> Kuf(fixed_dofs.size(), nf), Kuu(fixed_dofs.size(), fixed_dofs.size());
  Kff.setFromTriplets(tff.begin(), tff.end());
  Kuf.setFromTriplets(tuf.begin(), tuf.end());
  Kuu.setFromTriplets(tuu.begin(), tuu.end());
  // Kept DOFs (free_dof_solver.h): every free DOF a load, a read-out or a support reaction
  // touches, i.e. of the nodes of the free vertices' hat loads and the columns of K_uf.
  std::vector<Eigen::Index> kept;
  {
    std::vector<char> touched(nf, 0);
    for (int v : model.free)
      for (const auto& [a, f] : setup.hat_loads[v])
        for (int k = 0; k < 3; ++k)
          if (dof_to_free[3 * a + k] >= 0) touched[dof_to_free[3 * a + k]] = 1;
    for (Eigen::Index c = 0; c < Kuf.outerSize(); ++c)
      if (Eigen::SparseMatrix<double>::InnerIterator(Kuf, c)) touched[c] = 1;
    for (Eigen::Index q = 0; q < nf; ++q)
      if (touched[q]) kept.push_back(q);
  }
  const Eigen::Index np3 = 3 * static_cast<Eigen::Index>(model.free.size());
  const Eigen::Index nu3 = 3 * static_cast<Eigen::Index>(fixed.size());
  const Eigen::Index nh3 = static_cast<Eigen::Index>(fixed_dofs.size());  // held DOFs (nodes of `support`)
  // Nodal forces at the held DOFs -> tractions at the fixed vertices, T (nu3 x nh3): spread
  // by the support weights (keeps resultant and moment), divided by the nodal areas.
  Eigen::SparseMatrix<double> T(nu3, nh3);
  {
    std::vector<Eigen::Triplet<double>> tt;
    for (size_t h = 0; h < support.nodes.size(); ++h)
      for (const auto& [i, w] : support.spread[h])
        for (int k = 0; k < 3; ++k) tt.emplace_back(3 * i + k, 3 * h + k, w / model.areas(fixed[i]));
    T.setFromTriplets(tt.begin(), tt.end());
  }
  // Reads of a solution u (free_dof_solver.h): rows [0, np3) the surface read u_i = int
  // phi_i u dA / a_i = sum_a (f_a(phi_i) / a_i) u_a (the nodal value for linear tets,
  // weight 1), rows [np3, np3 + nu3) the support tractions of the nodal forces K_uf u_f,
  // T K_uf u_f (one read per fixed-vertex DOF, not per held DOF: quadratic tets hold
  // midside nodes too). The surface read's weights on held DOFs apply to moving-support
  // columns (`held_read`).
  Eigen::SparseMatrix<double> G(nf, np3 + nu3), held_read(np3, nh3);
  {
    std::vector<Eigen::Triplet<double>> tg, th;
    for (size_t i = 0; i < model.free.size(); ++i) {
      const int v = model.free[i];
      for (const auto& [a, f] : setup.hat_loads[v]) {
        const double w = setup.tets.quadratic() ? f / setup.areas(v) : 1.0;
        for (int k = 0; k < 3; ++k) {
          const int q = 3 * a + k, r = 3 * static_cast<int>(i) + k;
          if (dof_to_free[q] >= 0) tg.emplace_back(dof_to_free[q], r, w);
          else th.emplace_back(r, dof_to_fixed[q], w);
        }
      }
    }
    const Eigen::SparseMatrix<double> TKuf = T * Kuf;  // nu3 x nf
    for (Eigen::Index c = 0; c < TKuf.outerSize(); ++c)
      for (Eigen::SparseMatrix<double>::InnerIterator it(TKuf, c); it; ++it)
        tg.emplace_back(c, np3 + it.row(), it.value());
    G.setFromTriplets(tg.begin(), tg.end());
    held_read.setFromTriplets(th.begin(), th.end());
  }
  const int list_vertices = static_cast<int>(model.columns.empty() ? model.free.size() : model.columns.size());
  const auto [range_first, range_last] = column_range(plan, list_vertices);
  FemColumnMethod method = choose_column_method(opt.column_method, opt.dense_memory_limit,
                                                static_cast<Eigen::Index>(kept.size()), G.cols(), 3LL * list_vertices,
                                                range_first != 0 || range_last != list_vertices, &rep.column_note);
  std::unique_ptr<FreeDofSolver> solver;
  if (method == FemColumnMethod::Forward) {
    try {
      solver = factor_for_forward(Kff, kept, G, N, opt.dense_memory_limit, opt.precision);
    } catch (const ForwardReadsTooLarge& e) {
      if (opt.column_method == FemColumnMethod::Forward)
        throw std::invalid_argument(std::string(e.what()) + "; use the column solves (--fem-columns solves)");
      rep.column_note = std::string(e.what()) + ": column solves instead";
      method = FemColumnMethod::Solves;
    }
  }
  if (method == FemColumnMethod::Schur) solver = factor_for_schur(Kff, kept, G, N);
  if (method == FemColumnMethod::Solves) solver = factor_for_solves(Kff, kept, G, N);
  rep.column_method = fem_column_method_name(method);
  rep.kept_dofs = static_cast<int>(kept.size());
  rep.reads = static_cast<int>(G.cols());
  rep.dense_seconds = solver->dense_seconds();
  rep.dense_bytes = solver->dense_bytes();
  rep.factor_seconds = seconds_since(t0) - rep.dense_seconds;

  std::ostringstream details;
  details << fem_discretisation(opt.element) << ": " << rep.tet_nodes << " nodes, " << rep.tets << " tets (TetGen q"
          << opt.tet.max_radius_edge_ratio << (setup.tets.quadratic() ? " o2" : "") << ", max volume ";
  if (opt.tet.max_volume > 0) details << opt.tet.max_volume << " m^3";
  else if (opt.tet.max_volume != 0 || graded) details << "none";
  else details << "from the surface spacing" << (setup.tets.quadratic() ? ", coarsened for quadratic tets" : "");
  if (graded) details << ", graded from the contactable vertices";
  details << "); " << solver->description() << held_interior_details(opt.hold_interior);
  stamp_provenance(model, "fem", opt.source, details.str());
  // Maxwell-Betti: Xi D_a^-1 = D_a^-1 F^T K_ff^-1 F D_a^-1 is symmetric (F: hat loads)
  model.reciprocal_gf = true;
  t0 = std::chrono::steady_clock::now();
  // A free vertex's hat load is its area times its read on the free DOFs (the read's
  // weights are f / a_j), so a block's loads are combinations W of the reads.
  const std::vector<int>& free_index = model.free_index();
  // Maxwell-Betti, Xi_ab / a_b = Xi_ba / a_a: when one forward run makes every point GF in
  // order, a block's surface rows before its own first read are earlier blocks' rows,
  // mirrored, and the product computes only the rest (about half of it overall). Their
  // rows are kept: 4 np3^2 bytes. Columns resumed from a partial file are not there to
  // mirror: from the first block that does not follow the last one on, every row is
  // computed.
  bool mirroring = method == FemColumnMethod::Forward && opt.hierarchical_level < 0 && model.columns.empty() &&
                   range_first == 0 && range_last == list_vertices &&
                   4.0 * static_cast<double>(np3) * static_cast<double>(np3) <= 0.5 * default_dense_memory_limit();
  Eigen::Index next_read = 0;
  struct Rows {  // an earlier block's surface rows [r0, np3) of its columns, reads r0, r0 + 1, ...
    Eigen::Index r0;
    Eigen::MatrixXd pp;
  };
  std::vector<Rows> earlier;
  const auto solve_block = [&](const std::vector<int>& block, Eigen::MatrixXd& pp, Eigen::MatrixXd& up) {
    const Eigen::Index nb = 3 * static_cast<Eigen::Index>(block.size());
    std::vector<Eigen::Triplet<double>> combination;
    Eigen::MatrixXd held_load = Eigen::MatrixXd::Zero(nh3, nb);  // (quadratic) hat loads on held midside nodes
    for (Eigen::Index c = 0; c < nb; ++c) {  // free vertex block[c/3], direction c%3
      // the hat loads of phi_k e_d: the point GF's, or (3.84) w_j-weighted over the hat's support
      const int d = static_cast<int>(c % 3);
      for (const auto& [j, w] : hier.load(model, block[c / 3])) {
        combination.emplace_back(3 * free_index[j] + d, c, w * setup.areas(j));
        for (const auto& [a, f] : setup.hat_loads[j])
          if (dof_to_free[3 * a + d] < 0) held_load(dof_to_fixed[3 * a + d], c) += f * w;
      }
    }
    Eigen::SparseMatrix<double> W(np3 + nu3, nb);
    W.setFromTriplets(combination.begin(), combination.end());  // sums repeated entries
    const Eigen::Index r0 = 3 * static_cast<Eigen::Index>(free_index[block[0]]);
    if (mirroring && r0 != next_read) {
      mirroring = false;
      std::vector<Rows>().swap(earlier);
    }
    const Eigen::MatrixXd P = solver->read_combination_from(W, mirroring ? r0 : 0);
    pp = P.topRows(np3);
    up = P.bottomRows(nu3) - T * held_load;  // support nodal forces (K u)_u - f_u, as tractions
    if (!mirroring) return;
    if (r0 + nb > np3 || 3 * static_cast<Eigen::Index>(free_index[block.back()]) + 3 != r0 + nb)
      throw std::logic_error("fem precompute: a mirrored GF block is not a run of reads");
    const auto area = [&](Eigen::Index read) { return setup.areas(model.free[read / 3]); };
    for (const Rows& e : earlier)
      for (Eigen::Index a = 0; a < e.pp.cols(); ++a) {
        const double area_a = area(e.r0 + a);
        for (Eigen::Index b = 0; b < nb; ++b) pp(e.r0 + a, b) = e.pp(r0 + b - e.r0, a) * area(r0 + b) / area_a;
      }
    earlier.push_back({r0, pp.bottomRows(np3 - r0)});
    next_read = r0 + nb;
  };
  const ColumnRunStats stats = run_columns(model, plan, std::max(1, opt.block_columns / 3),
                                           opt.precision, opt.progress, solve_block);
  rep.mirrored = mirroring && stats.computed > 0;
  std::vector<Rows>().swap(earlier);
  rep.gf_columns = 3 * stats.computed;
  rep.resumed_columns = 3 * stats.resumed;
  // Fixed-vertex columns: unit displacement of support DOF r, K_ff u_f = -K_fu e_r, and
  // the support nodal forces K_uu e_r + K_uf u_f, as tractions.
  if (opt.fixed_columns) {
    // S: unit displacement of fixed-vertex DOF -> held-DOF displacements (support weights)
    std::vector<Eigen::Triplet<double>> ts;
    for (size_t h = 0; h < support.nodes.size(); ++h)
      for (const auto& [i, w] : support.spread[h])
        for (int k = 0; k < 3; ++k) ts.emplace_back(3 * h + k, 3 * i + k, w);
    Eigen::SparseMatrix<double> S(nh3, nu3);
    S.setFromTriplets(ts.begin(), ts.end());
    const Eigen::SparseMatrix<double> KfuS = Eigen::SparseMatrix<double>(Kuf.transpose()) * S;
    const Eigen::SparseMatrix<double> KuuS = Kuu * S;
    Eigen::MatrixXd pu(np3, nu3), uu(nu3, nu3), pb, ub;
    for (Eigen::Index c0 = 0; c0 < nu3; c0 += opt.block_columns) {
      const Eigen::Index nb = std::min<Eigen::Index>(opt.block_columns, nu3 - c0);
      const Eigen::MatrixXd P = solver->read(-KfuS.middleCols(c0, nb));
      pb = P.topRows(np3) + held_read * S.middleCols(c0, nb);
      ub = Eigen::MatrixXd(T * KuuS.middleCols(c0, nb)) + P.bottomRows(nu3);
      pu.middleCols(c0, nb) = pb;
      uu.middleCols(c0, nb) = ub;
    }
    model.xi_pu = GFMatrix(pu, opt.precision);
    model.xi_uu = GFMatrix(uu, opt.precision);
  }
  // Body force (eq. 2.19): consistent nodal loads of a unit nondimensional body force,
  // int N_a dV per node, in each direction.
  {
    const Eigen::VectorXd node_load = nodal_volume_loads(setup.tets);
    std::vector<Eigen::Triplet<double>> t;
    for (int i = 0; i < N; ++i)
      for (int k = 0; k < 3; ++k)
        if (dof_to_free[3 * i + k] >= 0) t.emplace_back(dof_to_free[3 * i + k], k, node_load(i));
    Eigen::SparseMatrix<double> rhs(nf, 3);
    rhs.setFromTriplets(t.begin(), t.end());
    const Eigen::MatrixXd P = solver->read(rhs);  // loads on every node: a full solve
    // support nodal force = (K u)_u - f_u: subtract the body load carried by the held nodes
    Eigen::MatrixXd held_body = Eigen::MatrixXd::Zero(nh3, 3);
    for (int i = 0; i < N; ++i)
      for (int k = 0; k < 3; ++k)
        if (dof_to_fixed[3 * i + k] >= 0) held_body(dof_to_fixed[3 * i + k], k) = node_load(i);
    model.gravity_pp = P.topRows(np3);
    model.gravity_up = P.bottomRows(nu3) - T * held_body;
  }
  rep.solve_seconds = seconds_since(t0) + rep.dense_seconds;

  if (setup_out) *setup_out = std::move(setup);
  return model;
}

}  // namespace deformable_gf
