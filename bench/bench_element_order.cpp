// Benchmark: FEM precompute run time against accuracy for element order (linear /
// quadratic tetrahedra) x interior density (TetGen's maximum tetrahedron volume), float64
// GFs, on two shapes:
// - the 10:1 cantilever of test/core/cantilever_beam.h (20 x 2 x 2 surface cells, clamped
//   at x = 0, nu = 0.3), every GF column: the tip deflection under the tip-face hats
//   against the Timoshenko beam (analytic), and the RMS (eq. 7.1) of Xi_pp against the
//   run with quadratic tets and the finest interior;
// - the same cantilever at three surface refinements (20 x 2 x 2, 40 x 4 x 4, 80 x 8 x 8
//   cells), each on the default interior of each element order (default_max_volume of
//   its surface): the tip deflection against the Timoshenko beam, which is defined the
//   same way on every surface (the tip-face hats' total and lever arm);
// - a whole body, the Stanford bunny (data/bunny.off in metres, bottom 5 % along y held as
//   gf_precompute --fix-bottom does, nu = 0.4 as its default) loaded at an ear tip: the
//   tip's 3 columns of Xi_pp over every free vertex, per unit nodal force, against
//   quadratic tets on the default interior (finer ones exceed a few GB; the coarser
//   quadratic rows show how far it is from converged); the RMS on the loaded ear (thin:
//   where linear tets lock) and on the rest of the body, apart. Interiors are multiples of
//   the one gf_precompute uses by default (default_max_volume).
// Each run is a child process, so its peak RSS is its own; a reference is computed first,
// in a child of its own that stores it in a temporary file (the parent runs no BLAS or
// OpenMP: a child forked after they started threads can hang).
//
// usage: bench_element_order [--quick]   (--quick: the two coarsest interiors and surfaces only)
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "bench_common.h"
#include "cantilever_beam.h"
#include "deformable_gf/mesh/off_file.h"
#include "deformable_gf/mesh/vertex_selection.h"
#include "deformable_gf/precompute/fem_precompute.h"

using namespace deformable_gf;

namespace {

struct Run {
  bool ok = false;
  int nodes = 0, tets = 0;
  double mesh = 0, factor = 0, solve = 0, total = 0, peak_mib = 0, tip_ratio = 0;
  double rms = 0, rms_ear = 0;  // cantilever: rms of all of Xi_pp; bunny: away from the ear, on it
  double ear_norm = 0;          // bunny: the ear's response norm / the reference's (< 1: too stiff)
};

GFModel compute(const TriangleMesh& s, const std::vector<int>& fixed, const std::vector<int>& columns, ElementOrder order,
                double max_volume, double nu, Run* r) {
  FemOptions opt;
  opt.element = order;
  opt.tet.max_volume = max_volume;
  opt.precision = GFPrecision::Float64;
  opt.columns.vertices = columns;
  FemReport rep;
  const auto t0 = bench::Clock::now();
  GFModel m = precompute_fem(s, fixed, nu, opt, &rep);
  if (r) {
    r->total = bench::seconds_since(t0);
    r->nodes = rep.tet_nodes;
    r->tets = rep.tets;
    r->mesh = rep.mesh_seconds + rep.assemble_seconds;
    r->factor = rep.factor_seconds;
    r->solve = rep.solve_seconds;
  }
  return m;
}

// `make` run in a child (its Run in `made`); its rows x cols result, or an empty matrix if
// the child failed.
Eigen::MatrixXd reference(Eigen::Index rows, Eigen::Index cols, const std::function<Eigen::MatrixXd(Run&)>& make,
                          Run& made) {
  const std::string path = "/tmp/bench_element_order_ref_" + std::to_string(getpid()) + ".bin";
  made = bench::in_child<Run>([&](Run& r) {
    const Eigen::MatrixXd x = make(r);
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(x.data()), x.size() * sizeof(double));
  });
  Eigen::MatrixXd x(rows, cols);
  std::ifstream in(path, std::ios::binary);
  const bool ok = made.ok && in.read(reinterpret_cast<char*>(x.data()), x.size() * sizeof(double));
  std::remove(path.c_str());
  return ok ? x : Eigen::MatrixXd();
}

void print_header(const std::string& accuracy) {
  std::printf("| element | max tet volume [m^3] | tets | nodes | mesh + assemble [s] | factor [s] | columns [s] | "
              "total [s] | peak [MiB] | %s |\n|",
              accuracy.c_str());
  for (int c = 0; c < 10 + std::count(accuracy.begin(), accuracy.end(), '|'); ++c) std::printf("---|");
  std::printf("\n");
}

void print_row(ElementOrder order, double v, const Run& r, const std::string& accuracy) {
  if (!r.ok) {
    std::printf("| %s | %.2e | failed |\n", element_order_name(order), v);
    return;
  }
  std::printf("| %s | %.2e | %d | %d | %.2f | %.2f | %.2f | %.2f | %.0f | %s |\n", element_order_name(order), v, r.tets,
              r.nodes, r.mesh, r.factor, r.solve, r.total, r.peak_mib, accuracy.c_str());
  std::fflush(stdout);
}

template <class... A>
std::string cells(const char* format, A... a) {
  char buf[96];
  std::snprintf(buf, sizeof buf, format, a...);
  return buf;
}

bool cantilever(bool quick) {
  const double nu = 0.3;
  const test::CantileverBeam beam = test::cantilever_beam({20, 2, 2});
  std::vector<double> volumes = {2e-5, 2.5e-6};  // m^3 (the beam is 1 m long)
  if (!quick) volumes.insert(volumes.end(), {3e-7, 6e-8});
  const Eigen::Index n3 = 3 * static_cast<Eigen::Index>(beam.surface.num_vertices() - beam.fixed.size());
  Run made;
  const Eigen::MatrixXd ref = reference(
      n3, n3,
      [&](Run& r) {
        return compute(beam.surface, beam.fixed, {}, ElementOrder::Quadratic, volumes.back(), nu, &r).xi_pp.to_double();
      },
      made);
  if (!ref.size()) return false;
  std::printf("cantilever 1 x 0.1 x 0.1, %d surface vertices, %zu free, every column; reference: quadratic, max volume "
              "%.1e\n\n",
              beam.surface.num_vertices(), beam.surface.num_vertices() - beam.fixed.size(), volumes.back());
  print_header("tip deflection / Timoshenko | Xi_pp RMS vs reference");
  for (ElementOrder order : {ElementOrder::Linear, ElementOrder::Quadratic})
    for (double v : volumes) {
      const Run r = bench::in_child<Run>([&](Run& r) {
        const GFModel m = compute(beam.surface, beam.fixed, {}, order, v, nu, &r);
        r.tip_ratio = beam.tip_deflection(m) / beam.beam_deflection(nu);
        r.rms = (m.xi_pp.to_double() - ref).norm() / ref.norm();
      });
      print_row(order, v, r, cells("%.4f | %.4f", r.tip_ratio, r.rms));
    }
  return true;
}

// Surface refinement: the default interior of each order on finer beam surfaces.
void cantilever_surfaces(bool quick) {
  const double nu = 0.3;
  std::vector<Eigen::Vector3i> surfaces = {{20, 2, 2}, {40, 4, 4}};
  if (!quick) surfaces.push_back({80, 8, 8});
  std::printf("\ncantilever 1 x 0.1 x 0.1 by surface refinement, every column, each on the default interior of its "
              "element order and surface (gf_precompute's defaults)\n\n"
              "| element | surface cells | surface vertices | tets | nodes | mesh + assemble [s] | factor [s] | "
              "columns [s] | total [s] | peak [MiB] | tip deflection / Timoshenko |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (ElementOrder order : {ElementOrder::Linear, ElementOrder::Quadratic})
    for (const Eigen::Vector3i& cells : surfaces) {
      const test::CantileverBeam beam = test::cantilever_beam(cells);
      const Run r = bench::in_child<Run>([&](Run& r) {
        const GFModel m = compute(beam.surface, beam.fixed, {}, order, 0, nu, &r);
        r.tip_ratio = beam.tip_deflection(m) / beam.beam_deflection(nu);
      });
      if (!r.ok) {
        std::printf("| %s | %d x %d x %d | failed |\n", element_order_name(order), cells.x(), cells.y(), cells.z());
        continue;
      }
      std::printf("| %s | %d x %d x %d | %d | %d | %d | %.2f | %.2f | %.2f | %.2f | %.0f | %.4f |\n",
                  element_order_name(order), cells.x(), cells.y(), cells.z(), beam.surface.num_vertices(), r.tets,
                  r.nodes, r.mesh, r.factor, r.solve, r.total, r.peak_mib, r.tip_ratio);
      std::fflush(stdout);
    }
}

// The tip's 3 columns of Xi_pp over every free vertex, divided by the tip's nodal area:
// the response to a unit nodal force, comparable between runs.
Eigen::MatrixXd tip_response(const GFModel& m, int tip) {
  std::vector<Eigen::Index> rows(m.xi_pp.rows());
  for (size_t i = 0; i < rows.size(); ++i) rows[i] = static_cast<Eigen::Index>(i);
  const Eigen::Index c = 3 * m.free_index()[tip];
  return m.xi_pp.gather(rows, {c, c + 1, c + 2}) / m.areas(tip);
}

bool bunny(bool quick) {
  const double nu = 0.4, ear_height = 0.85;
  TriangleMesh s = read_off(std::string(DGF_SOURCE_DIR) + "/data/bunny.off");
  s.vertices *= 0.01;  // metres, as gf_precompute --scale 0.01 (scripts/make_bench_models.sh)
  const std::vector<int> fixed = select_bottom_fraction(s, 1, 0.05);
  // the load: the highest vertex, an ear tip
  int tip = 0;
  for (int v = 1; v < s.num_vertices(); ++v)
    if (s.vertices(1, v) > s.vertices(1, tip)) tip = v;
  // the loaded ear: what the tip reaches over edges above ear_height of the height (the
  // ears part from the head and from each other below it)
  const double y0 = s.vertices.row(1).minCoeff(), cut = y0 + ear_height * (s.vertices(1, tip) - y0);
  std::vector<char> ear(s.num_vertices(), 0);
  ear[tip] = 1;
  for (bool grew = true; grew;) {
    grew = false;
    for (int f = 0; f < s.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = s.faces(k, f), b = s.faces((k + 1) % 3, f);
        if (ear[a] != ear[b] && s.vertices(1, a) > cut && s.vertices(1, b) > cut) ear[a] = ear[b] = 1, grew = true;
      }
  }
  const double v0 = default_max_volume(s);
  // multiples of v0
  std::vector<double> factors = {16, 4};
  if (!quick) factors = {16, kQuadraticInteriorCoarsening, 4, 1, 0.25, 1.0 / 16};
  const double ref_factor = quick ? 4 : 1;
  const Eigen::Index n3 = 3 * static_cast<Eigen::Index>(s.num_vertices() - fixed.size());
  Run made;
  const Eigen::MatrixXd ref = reference(
      n3, 3,
      [&](Run& r) { return tip_response(compute(s, fixed, {tip}, ElementOrder::Quadratic, ref_factor * v0, nu, &r), tip); },
      made);
  if (!ref.size()) return false;
  // the ear's rows of the response (rows: the free vertices in id order, 3 each)
  std::vector<Eigen::Index> on_ear;
  for (int v = 0, row = 0; v < s.num_vertices(); ++v) {
    if (std::binary_search(fixed.begin(), fixed.end(), v)) continue;
    if (ear[v])
      for (int d = 0; d < 3; ++d) on_ear.push_back(3 * row + d);
    ++row;
  }
  Eigen::MatrixXd ear_mask = Eigen::MatrixXd::Zero(n3, 3);
  for (Eigen::Index i : on_ear) ear_mask.row(i).setOnes();
  const Eigen::MatrixXd away_mask = Eigen::MatrixXd::Ones(n3, 3) - ear_mask;
  const auto rms = [&](const Eigen::MatrixXd& u, const Eigen::MatrixXd& mask) {
    return mask.cwiseProduct(u - ref).norm() / mask.cwiseProduct(ref).norm();
  };
  const size_t free_count = n3 / 3, ear_count = on_ear.size() / 3;
  std::printf("\nbunny (data/bunny.off x 0.01 m), %d vertices, bottom 5 %% along y held (%zu), nu = %g; load: the ear tip "
              "(the highest vertex, %d; its 3 columns only); ear: the %zu free vertices the tip reaches over edges above "
              "%.0f %% of the height, away: the other %zu; x default: multiples of the linear default interior "
              "(default_max_volume) %.2e m^3, gf_precompute's default rows marked (quadratic at %g x); reference: "
              "quadratic at %g x the default, %d tets, %d nodes, %.1f s, %.0f MiB\n\n",
              s.num_vertices(), fixed.size(), nu, tip, ear_count, 100 * ear_height, free_count - ear_count, v0,
              kQuadraticInteriorCoarsening, ref_factor,
              made.tets, made.nodes, made.total, made.peak_mib);
  print_header("x default | RMS away | RMS ear | ear norm / reference");
  for (ElementOrder order : {ElementOrder::Linear, ElementOrder::Quadratic})
    for (double f : factors) {
      if (order == ElementOrder::Quadratic && f <= ref_factor) {
        if (f == ref_factor) print_row(order, f * v0, made, cells("%g | reference | reference | 1", f));
        continue;
      }
      const Run r = bench::in_child<Run>([&](Run& r) {
        const Eigen::MatrixXd u = tip_response(compute(s, fixed, {tip}, order, f * v0, nu, &r), tip);
        r.rms = rms(u, away_mask);
        r.rms_ear = rms(u, ear_mask);
        r.ear_norm = ear_mask.cwiseProduct(u).norm() / ear_mask.cwiseProduct(ref).norm();
      });
      const bool is_default = f == default_max_volume(s, order) / v0;
      print_row(order, f * v0, r,
                cells("%g%s | %.2f %% | %.2f %% | %.3f", f, is_default ? " (default)" : "", 100 * r.rms, 100 * r.rms_ear,
                      r.ear_norm));
    }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = bench::parse_args(argc, argv, "bench_element_order [--quick]").quick;
  if (!cantilever(quick)) {
    std::fprintf(stderr, "bench_element_order: a reference run failed\n");
    return 1;
  }
  cantilever_surfaces(quick);
  if (!bunny(quick)) {
    std::fprintf(stderr, "bench_element_order: a reference run failed\n");
    return 1;
  }
  return 0;
}
