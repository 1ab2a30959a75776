// gf_compress: wavelet-compressed GF model (thesis 3.2; gf_columns "wavelet" in the model file) from a dense one.
#include <chrono>
#include <cstdio>

#include "cli_args.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/multires/definite_compression.h"
#include "deformable_gf/multires/wavelet_gf.h"

using namespace deformable_gf;

int main(int argc, char** argv) {
  const char* usage =
      "usage: gf_compress --epsilon E --basis linear|butterfly [--unlifted] [--threshold-base]\n"
      "                   [--repair local|uniform | --allow-indefinite] IN.h5 OUT.h5\n"
      "  OUT.h5 is written atomically; it may replace a complete model, never IN.h5, a checkpoint or another file\n"
      "  E in (0, 1): relative block threshold, eps_l = 2^(l-L) E on level l (thesis 3.49-3.51)\n"
      "  a definite model stays definite: if the thresholding made it indefinite, point compliances are\n"
      "  added, the same fraction at every contactable vertex (--repair uniform, default) or only where\n"
      "  its low modes live (--repair local); --allow-indefinite: not\n";
  try {
    const auto a = cli::parse(argc, argv, {"--unlifted", "--threshold-base", "--allow-indefinite", "--help"},
                               {"--epsilon", "--basis", "--repair"});
    if (a.count("--help")) {
      std::fputs(usage, stdout);
      return 0;
    }
    if (a.positional.size() != 2) throw std::invalid_argument("need exactly one input and one output file");
    const std::string in = a.positional[0], out = a.positional[1];
    cli::check_output(out, {in}, true);
    if (!a.count("--epsilon")) throw std::invalid_argument("--epsilon is required");
    CompressOptions o;
    o.epsilon = cli::to_double("--epsilon", a.at("--epsilon"));
    if (!(o.epsilon > 0 && o.epsilon < 1))
      throw std::invalid_argument("--epsilon must be in (0, 1), got " + a.at("--epsilon"));
    o.wavelet.basis = parse_wavelet_basis(a.count("--basis") ? a.at("--basis") : "linear");
    o.wavelet.lifted = !a.count("--unlifted");
    o.threshold_base = a.count("--threshold-base") > 0;
    const auto t0 = std::chrono::steady_clock::now();
    GFModel m = load_model(in);
    if (m.wavelet) throw std::invalid_argument("'" + in + "' is already wavelet-compressed");
    const SubdivisionHierarchy h = model_hierarchy(m);
    auto w = compress_gf(m, h, o);
    const std::string repair = a.count("--repair") ? a.at("--repair") : "uniform";
    if (repair != "local" && repair != "uniform")
      throw std::invalid_argument("--repair must be local or uniform, got '" + repair + "'");
    if (a.count("--repair") && a.count("--allow-indefinite"))
      throw std::invalid_argument("--repair and --allow-indefinite exclude each other");
    const DefiniteRepair how_repaired = repair == "local" ? DefiniteRepair::Local : DefiniteRepair::Uniform;
    std::string definite;
    if (!a.count("--allow-indefinite")) {
      const DefiniteCompression d = keep_compression_definite(m, h, *w, 1e-3, 3000, 32768, 4, how_repaired);
      char line[640];
      const std::string how = std::string(method_name(d.method)) + " on " + std::to_string(d.size) + " scalars" +
                              (d.method == DefiniteCompression::Method::Lanczos
                                   ? ", " + std::to_string(d.products) + " products" + (d.converged ? "" : ", not converged")
                                   : std::string());
      char cert[200] = "";
      if (d.cholesky_attempts > 0)
        std::snprintf(cert, sizeof(cert),
                      "; certified positive definite by a dense Cholesky factorisation (%d attempt%s, %.1f s; the "
                      "input's %.1f s)",
                      d.cholesky_attempts, d.cholesky_attempts == 1 ? "" : "s", d.certificate_seconds, d.input_seconds);
      if (!d.checked)
        std::snprintf(line, sizeof(line), "definiteness not kept: %s", d.why.c_str());
      else if (d.shift > 0 && how_repaired == DefiniteRepair::Local)
        std::snprintf(line, sizeof(line),
                      "thresholding made the compliance indefinite (smallest eigenvalue of the Jacobi-scaled "
                      "symmetric part %.3g, uncompressed %.3g; %s): %lld of %lld contactable scalars softened where "
                      "the low modes live (%d eigen-searches), by %.3g of their own compliance on average over the "
                      "set, at most %.3g; smallest now %.3g%s",
                      d.compressed_min, d.input_min, how.c_str(), static_cast<long long>(d.softened_scalars),
                      static_cast<long long>(d.size), d.rounds, d.softening.mean(), d.shift, d.after_min, cert);
      else if (d.shift > 0)
        std::snprintf(line, sizeof(line),
                      "thresholding made the compliance indefinite (smallest eigenvalue of the Jacobi-scaled "
                      "symmetric part %.3g, uncompressed %.3g; %s): every contactable vertex softened by %.3g of its own "
                      "compliance, smallest now %.3g%s",
                      d.compressed_min, d.input_min, how.c_str(), d.shift, d.after_min, cert);
      else
        std::snprintf(line, sizeof(line), "compliance definite (smallest eigenvalue of the Jacobi-scaled symmetric "
                      "part %.3g, uncompressed %.3g; %s)%s", d.compressed_min, d.input_min, how.c_str(), cert);
      definite = std::string("; ") + line;
    }
    const std::vector<int> cols = m.column_positions();
    // errors chunk by chunk, and the file written from the sparse blocks: a 10k-vertex
    // model needs no decompressed or double copy of its 3.4 GB dense matrix
    const GFError e = gf_error(m.xi_pp, *w, WaveletRowSpace(h, w->domains_pp, m.free_index(), m.areas, o.wavelet), cols);
    m.wavelet = w;
    save_model(m, out);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%s: %s wavelets, eps %g%s, %d levels: Xi_pp %lld nonzero blocks (compression %.1f), Xi_up %lld; "
                "RMS error %.3g, MAX error %.3g (eqs. 7.1-7.2)%s; %.2f s\n",
                out.c_str(), wavelet_name(o.wavelet).c_str(), o.epsilon, o.threshold_base ? " (base thresholded)" : "",
                h.levels(), static_cast<long long>(w->pp.nnz()), compression_ratio(*w, static_cast<int>(cols.size())),
                static_cast<long long>(w->up.nnz()), e.rms, e.max, definite.c_str(), secs);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gf_compress: %s\n%s", e.what(), usage);
    cli::exit_after_error();
  }
}
