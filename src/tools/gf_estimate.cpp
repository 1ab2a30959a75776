// gf_estimate: a measured GF model (thesis 6.2) from probe measurements and the rest mesh.
#include <chrono>
#include <cstdio>
#include <fstream>

#include "cli_args.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/measured/measured_model.h"
#include "deformable_gf/mesh/mesh_io.h"
#include "deformable_gf/mesh/vertex_selection.h"

using namespace deformable_gf;

namespace {

const char* kUsage =
    "usage: gf_estimate --measurements FILE.csv (--mesh REST.off [--scale S] | --model M.h5)\n"
    "                   --shear-modulus G (--fix-vertices FILE | --fix-bottom F [--axis x|y|z] | --detect-fixed D)\n"
    "                   --output OUT.h5 [options]\n"
    "  --measurements FILE  probe measurements (docs/file_format.md, \"Probe measurements\")\n"
    "  --mesh FILE          rest surface in the object frame (OFF from gf_remesh keeps the levels), x S = metres\n"
    "  --model FILE         take the rest surface (and nothing else) from a model file\n"
    "  --shear-modulus G    [Pa] the GFs are made nondimensional with it; run the model with the same G\n"
    "  --fix-vertices FILE  support: text file of vertex ids\n"
    "  --fix-bottom F       support: the lowest fraction F of the extent along --axis (default z)\n"
    "  --detect-fixed D     support: vertices no press moved more than D metres\n"
    "  --odd shifted|linear|none  odd vertices not pressed: inferred from their parent edge (default shifted, 6.2.3)\n"
    "  --plain-least-squares      no robust weighting or rejection of outlying presses\n"
    "  --reciprocal         impose reciprocity and positive compliance (nearest symmetric definite compliance)\n"
    "  --max-point-distance M     point records farther than M metres from the rest surface are ignored (default 0.01)\n"
    "  --min-point-weight W       a vertex is observed through points with weight >= W (default 0.5)\n"
    "  --poisson NU         recorded in the model only (default 0.4)\n"
    "  --precision float32|float64  GF storage (default float32)\n"
    "  --report FILE.csv    per pressed vertex: presses, rank, rows observed and filled, rejected, residual, uncertainty\n"
    "  --output FILE        the model (HDF5), written atomically\n";

void write_report(const std::string& path, const GFModel& model, const MeasuredModelReport& r) {
  write_atomically(path, [&](const std::string& tmp) {
    std::ofstream f(tmp);
    f << "vertex,presses,rank,observed_rows,filled_rows,rejected,residual_rms_m,uncertainty_x,uncertainty_y,uncertainty_z\n";
    const std::vector<int> cols = model.columns.empty() ? model.free : model.columns;
    for (const MeasuredColumnReport& c : r.pressed) {
      const size_t at = std::lower_bound(cols.begin(), cols.end(), c.vertex) - cols.begin();
      f << c.vertex << "," << c.presses << "," << c.rank << "," << c.observed_rows << "," << c.filled_rows << ","
        << c.rejected << "," << c.residual_rms_m;
      for (int k = 0; k < 3; ++k) f << "," << model.column_uncertainty(3 * at + k);
      f << "\n";
    }
    f.flush();
    if (!f) throw std::runtime_error("cannot write the report '" + path + "'");
  });
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const auto a = cli::parse(argc, argv, {"--plain-least-squares", "--reciprocal", "--help"},
                              {"--measurements", "--mesh", "--scale", "--model", "--shear-modulus", "--fix-vertices",
                               "--fix-bottom", "--axis", "--detect-fixed", "--odd", "--max-point-distance",
                               "--min-point-weight", "--poisson", "--precision", "--report", "--output"});
    if (a.count("--help")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (!a.positional.empty()) throw std::invalid_argument("unexpected argument '" + a.positional[0] + "'");
    for (const char* req : {"--measurements", "--shear-modulus", "--output"})
      if (!a.count(req)) throw std::invalid_argument(std::string(req) + " is required");
    if (a.count("--mesh") == a.count("--model")) throw std::invalid_argument("give exactly one of --mesh and --model");
    if (a.count("--scale") && !a.count("--mesh")) throw std::invalid_argument("--scale applies to --mesh only");
    const std::string out = a.at("--output");
    std::vector<std::string> inputs = {a.at("--measurements"), a.count("--mesh") ? a.at("--mesh") : a.at("--model")};
    if (a.count("--fix-vertices")) inputs.push_back(a.at("--fix-vertices"));
    cli::check_output(out, inputs, true);
    if (a.count("--report")) {
      cli::check_output(a.at("--report"), inputs, false);
      if (a.at("--report") == out) throw std::invalid_argument("--report and --output are the same file");
    }
    MeasuredModelOptions o;
    o.shear_modulus_pa = cli::to_double("--shear-modulus", a.at("--shear-modulus"));
    if (!(o.shear_modulus_pa > 0)) throw std::invalid_argument("--shear-modulus must be positive");
    if (a.count("--poisson")) o.poisson_ratio = cli::to_double("--poisson", a.at("--poisson"));
    if (!(o.poisson_ratio > -1 && o.poisson_ratio < 0.5)) throw std::invalid_argument("--poisson must be in (-1, 0.5)");
    const std::string odd = a.count("--odd") ? a.at("--odd") : "shifted";
    if (odd == "none") o.infer_odd = false;
    else if (odd == "linear") o.odd = OddInference::Linear;
    else if (odd != "shifted") throw std::invalid_argument("--odd must be shifted, linear or none, got '" + odd + "'");
    o.fit.robust = !a.count("--plain-least-squares");
    o.reciprocal = a.count("--reciprocal") > 0;
    if (a.count("--max-point-distance"))
      o.points.max_distance_m = cli::to_double("--max-point-distance", a.at("--max-point-distance"));
    if (a.count("--min-point-weight")) o.points.min_weight = cli::to_double("--min-point-weight", a.at("--min-point-weight"));
    if (!(o.points.max_distance_m > 0) || !(o.points.min_weight > 0))
      throw std::invalid_argument("--max-point-distance and --min-point-weight must be positive");
    const std::string prec = a.count("--precision") ? a.at("--precision") : "float32";
    if (prec != "float32" && prec != "float64") throw std::invalid_argument("--precision must be float32 or float64");
    o.precision = prec == "float32" ? GFPrecision::Float32 : GFPrecision::Float64;
    const int supports = static_cast<int>(a.count("--fix-vertices") + a.count("--fix-bottom") + a.count("--detect-fixed"));
    if (supports != 1) throw std::invalid_argument("give exactly one of --fix-vertices, --fix-bottom and --detect-fixed");
    if (a.count("--axis") && !a.count("--fix-bottom")) throw std::invalid_argument("--axis applies to --fix-bottom only");

    const auto t0 = std::chrono::steady_clock::now();
    TriangleMesh rest;
    if (a.count("--mesh")) {
      rest = read_mesh(a.at("--mesh"), a.count("--scale") ? cli::to_double("--scale", a.at("--scale")) : 1.0);
    } else {
      const GFModel m = load_model(a.at("--model"));
      rest = m.mesh;
      rest.vertices *= m.length_scale_m;
    }
    if (a.count("--fix-vertices")) {
      o.fixed = read_vertex_list(a.at("--fix-vertices"), rest.num_vertices());
      if (o.fixed.empty()) throw std::invalid_argument("'" + a.at("--fix-vertices") + "' lists no vertex");
    } else if (a.count("--fix-bottom")) {
      const std::string ax = a.count("--axis") ? a.at("--axis") : "z";
      if (ax != "x" && ax != "y" && ax != "z") throw std::invalid_argument("--axis must be x, y or z");
      o.fixed = select_bottom_fraction(rest, ax[0] - 'x', cli::to_double("--fix-bottom", a.at("--fix-bottom")));
      if (o.fixed.empty()) throw std::invalid_argument("--fix-bottom selects no vertex");
    } else {
      o.fixed_threshold_m = cli::to_double("--detect-fixed", a.at("--detect-fixed"));
      if (!(o.fixed_threshold_m > 0)) throw std::invalid_argument("--detect-fixed must be positive");
    }
    const ProbeMeasurements meas = read_probe_measurements(a.at("--measurements"), rest.num_vertices());
    o.source = a.at("--measurements");
    MeasuredModelReport report;
    const GFModel model = estimate_measured_model(rest, meas, o, &report);
    save_model(model, out);
    if (a.count("--report")) write_report(a.at("--report"), model, report);
    int partial = 0, rejected = 0;
    double worst = 0;
    for (const MeasuredColumnReport& c : report.pressed) {
      partial += c.rank < 3;
      rejected += c.rejected;
      worst = std::max(worst, c.residual_rms_m);
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (report.raised_eigenvalues >= 0)
      std::printf("reciprocal: compliance symmetrised, %d eigenvalues raised to make it positive definite\n",
                  report.raised_eigenvalues);
    for (size_t w = 0; w < report.warnings.size() && w < 10; ++w) std::printf("warning: %s\n", report.warnings[w].c_str());
    if (report.warnings.size() > 10) std::printf("warning: ... and %zu more\n", report.warnings.size() - 10);
    std::printf("%s: measured model, %zu presses at %zu vertices (%d pressed in fewer than 3 directions), "
                "%zu odd vertices inferred, support %s (%zu vertices); %d observations rejected; largest RMS "
                "residual %.3g m; %.2f s\n",
                out.c_str(), meas.presses.size(), report.pressed.size(), partial, report.inferred.size(),
                report.fixed_detected ? "detected" : "given", report.fixed.size(), rejected, worst, secs);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gf_estimate: %s\n%s", e.what(), kUsage);
    cli::exit_after_error();
  }
}
