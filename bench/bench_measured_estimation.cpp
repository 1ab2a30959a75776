// Measured GF models (thesis 6.2) from a synthetic probing session: the FEM nodule (L = 3,
// 258 vertices, bottom 15% held, G = 10 kPa) is the real object; a robot presses the free
// vertices of a constraint level in three directions each (gf_probe_plan's plan,
// --directions 3), six depth cameras around the object track markers at the vertices
// (measured/synthetic_probing.h), and gf_estimate's estimate (measured/measured_model.h:
// robust block fits, Laplace fill 6.2.2, shifted odd-vertex inference 6.2.3) is compared
// with the truth. Swept: the noise (force noise sigma as a fraction of the 1 N press and
// marker depth noise sigma as the same fraction of the press's peak displacement), the
// fraction of marker records missing (dropped at random per press, except the pressed
// vertex's, which the robot's kinematics gives), the probing level, the repeats per
// direction, and two variants: without the probe tip's position (the pressed vertex then
// only as the cameras see it) and with reciprocity imposed (gf_estimate --reciprocal).
// Reported per row: the relative RMS error of the estimated GF
// columns (pressed and inferred) over every free row, the relative error of the force of
// a 1 mm normal poke at the top vertex through the CMA, the presses and the probing time a
// robot needs (presses x --seconds-per-press), and the estimate's time. Last: the wavelet
// compression (6.2.4) of one measured model as gf_compress makes it (kept definite), its
// ratio and GF error against the truth.
//
//   bench_measured_estimation [--quick] [--out DIR] [--seconds-per-press S]
#include <cstdio>
#include <random>

#include "bench_common.h"
#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/measured/measured_model.h"
#include "deformable_gf/measured/probe_plan.h"
#include "deformable_gf/measured/synthetic_probing.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/multires/definite_compression.h"
#include "deformable_gf/multires/wavelet_gf.h"
#include "deformable_gf/precompute/fem_precompute.h"

using namespace deformable_gf;
using namespace deformable_gf::bench;

namespace {

constexpr double kG = 1e4;  // [Pa]

struct Row {
  int level, repeats;
  double noise, missing;
  bool tip = true, reciprocal = false;
  const char* variant() const { return !tip ? "no tip" : reciprocal ? "reciprocal" : "plain"; }
};

// Relative RMS error (eq. 7.1) of the model's GF columns over every free row, against the
// truth's, in the all-vertex layout (support rows are zero in both).
double column_error(const GFModel& est, const GFModel& truth) {
  return gf_error(all_vertex_gf(truth), all_vertex_gf(est), est.columns.empty() ? est.free : est.columns).rms;
}

// Force [N] of a 1 mm press along -z at vertex v, all other vertices free (CMA, 2.3).
Eigen::Vector3d poke(std::shared_ptr<const GFModel> m, int v) {
  CapacitanceSolver s(m, kG);
  s.set_constraints({v});
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, 1);
  u(2, 0) = -0.001;
  return s.solve(u).nodal_forces.col(0);
}

SyntheticProbingOptions probing(const Row& r, double peak_m) {
  SyntheticProbingOptions o;
  o.shear_modulus_pa = kG;
  o.directions = 3;
  o.repeats = r.repeats;
  o.force_noise_n = r.noise * 1.0;
  o.seed = 11;
  for (const Eigen::Vector3d& eye : {Eigen::Vector3d(0.3, 0, 0.01), Eigen::Vector3d(-0.3, 0, 0.01), Eigen::Vector3d(0, 0.3, 0.01),
                                    Eigen::Vector3d(0, -0.3, 0.01), Eigen::Vector3d(0.01, 0, 0.3), Eigen::Vector3d(0.01, 0, -0.3)}) {
    DepthCamera c;
    c.camera_in_world = camera_looking_at(eye, Eigen::Vector3d::Zero());
    c.depth_noise_m = r.noise * peak_m;
    o.cameras.push_back(c);
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds_per_press = 10;
  const Args args = parse_args(argc, argv, "bench_measured_estimation [--quick] [--out DIR] [--seconds-per-press S]",
                               [&](int i) {
                                 if (std::string(argv[i]) != "--seconds-per-press" || i + 1 >= argc) return -1;
                                 seconds_per_press = std::atof(argv[i + 1]);
                                 return 1;
                               });
  std::printf("```\n%s\n", use_blas_threads(1).c_str());  // plain text: a Markdown code block
  const TriangleMesh mesh = nodule(3).mesh;
  FemOptions fo;
  // linear tets: this bench measures estimation from probing, not the element order (bench_element_order)
  fo.element = ElementOrder::Linear;
  fo.precision = GFPrecision::Float64;
  const auto truth = std::make_shared<const GFModel>(precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, fo));
  const SubdivisionHierarchy h = model_hierarchy(*truth);
  TriangleMesh rest = truth->mesh;
  rest.vertices *= truth->length_scale_m;
  Eigen::Index top;
  truth->mesh.vertices.row(2).maxCoeff(&top);
  const Eigen::Vector3d f_truth = poke(truth, static_cast<int>(top));
  const double peak_m = press_displacement(*truth, kG, static_cast<int>(top), Eigen::Vector3d(0, 0, -1)).colwise().norm().maxCoeff();

  std::vector<Row> rows;
  for (double noise : {0.0, 0.01, 0.03, 0.1}) rows.push_back({3, 1, noise, 0.0});  // noise
  for (int k : {1, 4, 16}) rows.push_back({3, k, 0.03, 0.0});                       // repeats
  for (double miss : {0.1, 0.3, 0.5}) rows.push_back({3, 1, 0.01, miss});          // missing markers
  for (int l : {1, 2}) rows.push_back({l, 1, 0.01, 0.0});                           // probing level (odd vertices inferred)
  rows.push_back({3, 1, 0.0, 0.0, false});                                          // the pressed vertex from the cameras only
  for (double noise : {0.01, 0.03, 0.1}) rows.push_back({3, 1, noise, 0.0, true, true});  // reciprocity imposed
  if (args.quick) rows = {{3, 1, 0.01, 0.0}, {2, 1, 0.01, 0.3}, {3, 1, 0.01, 0.0, true, true}};

  Csv csv(args, "measured_estimation", {"variant", "level", "repeats", "noise", "missing", "presses", "probing_hours",
                                         "gf_rms_error", "poke_force_error", "estimate_s"});
  std::printf("%-10s %5s %7s %6s %7s %7s %9s %12s %12s %10s\n", "variant", "level", "repeats", "noise", "missing", "presses",
              "robot [h]", "GF RMS err", "poke F err", "estim. [s]");
  std::shared_ptr<const GFModel> kept;
  for (const Row& r : rows) {
    const ProbePlan plan = plan_probes(h, truth->length_scale_m, r.level, truth->fixed, {PressSpec::Kind::Force, 1.0});
    ProbeMeasurements m = session_measurements(simulate_probing(*truth, plan, probing(r, peak_m)));
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> uni(0, 1);
    for (ProbePress& p : m.presses) {  // markers lost (occlusion, tracking), per press
      p.has_tip = r.tip;
      std::vector<ObservedDisplacement> kept_d;
      for (const ObservedDisplacement& d : p.displacements)  // the robot's kinematics gives the pressed vertex's
        if (d.vertex == p.vertex || uni(rng) >= r.missing) kept_d.push_back(d);
      p.displacements = std::move(kept_d);
    }
    MeasuredModelOptions eo;
    eo.shear_modulus_pa = kG;
    eo.fixed = truth->fixed;
    eo.reciprocal = r.reciprocal;
    std::shared_ptr<const GFModel> est;
    const double t = time_seconds([&] { est = std::make_shared<const GFModel>(estimate_measured_model(rest, m, eo)); });
    const double err = column_error(*est, *truth);
    const double ferr = est->column_mask()[top] ? (poke(est, static_cast<int>(top)) - f_truth).norm() / f_truth.norm() : NAN;
    const double hours = m.presses.size() * seconds_per_press / 3600.0;
    std::printf("%-10s %5d %7d %6.3f %7.2f %7zu %9.2f %12.4f %12.4f %10.3f\n", r.variant(), r.level, r.repeats, r.noise,
                r.missing, m.presses.size(), hours, err, ferr, t);
    csv.row({std::string("\"") + r.variant() + "\"", num(r.level), num(r.repeats), num(r.noise), num(r.missing),
             num(m.presses.size()), num(hours), num(err), num(ferr), num(t)});
    if (r.level == 3 && r.repeats == 1 && r.noise == 0.01 && r.missing == 0 && r.reciprocal) kept = est;
  }
  if (kept) {  // 6.2.4: the measured model compressed as gf_compress does (kept definite)
    const int cols = static_cast<int>(kept->columns.empty() ? kept->free.size() : kept->columns.size());
    for (double eps : {0.02, 0.05}) {
      CompressOptions co;
      co.epsilon = eps;
      auto w = compress_gf(*kept, h, co);
      const DefiniteCompression d = keep_compression_definite(*kept, h, *w);
      const GFModel wm = with_wavelet_gf(*kept, h, w);
      std::printf("compressed (reciprocal estimate at noise 0.01, lifted linear, eps %.2f): ratio %.1f, GF RMS error "
                  "against the truth %.4f (uncompressed %.4f), definiteness %s, point compliance %.3g\n",
                  eps, compression_ratio(*w, cols), column_error(wm, *truth), column_error(*kept, *truth),
                  d.checked ? "kept" : d.why.c_str(), d.shift);
    }
  }
  std::printf("```\n");
  return 0;
}
