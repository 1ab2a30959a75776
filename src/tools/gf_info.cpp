// gf_info: what a GF model file holds and how healthy its compliance is (model/model_health.h);
// exits non-zero if it is not a valid model, and with --check if its compliance is indefinite.
#include <algorithm>
#include <cstdio>

#include "cli_args.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/model/model_health.h"
#include "deformable_gf/multires/wavelet_gf.h"

using namespace deformable_gf;

namespace {

const char* kUsage =
    "usage: gf_info [options] MODEL_FILE\n"
    "  --no-health          skip the health section (reciprocity, eigenvalues, force balance)\n"
    "  --exact-limit N      scalar size up to which the whole compliance block is formed (default 6000)\n"
    "  --eigen-limit N      scalar size up to which all eigenvalues are computed (default 3000)\n"
    "  --sample-rows N      rows sampled for reciprocity above the exact limit (default 300)\n"
    "  --check              exit 3 if the compliance is indefinite\n"
    "exit status: 0 valid, 1 invalid model, 2 usage, 3 indefinite (with --check)\n";

}  // namespace

int main(int argc, char** argv) {
  cli::Args args;
  HealthOptions health_opt;
  try {
    args = cli::parse(argc, argv, {"--help", "--no-health", "--check"},
                      {"--exact-limit", "--eigen-limit", "--sample-rows"});
    if (args.count("--help") || args.positional.size() != 1) {
      std::fprintf(stderr, "%s", kUsage);
      return 2;
    }
    auto limit = [&](const char* name, Eigen::Index& value) {
      if (!args.count(name)) return;
      const int v = cli::to_int(name, args[name]);
      if (v < 3) throw std::invalid_argument(std::string(name) + " must be at least 3");
      value = v;
    };
    limit("--exact-limit", health_opt.exact_limit);
    limit("--eigen-limit", health_opt.eigen_limit);
    limit("--sample-rows", health_opt.sample_rows);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gf_info: %s\n%s", e.what(), kUsage);
    return 2;
  }
  const bool health = !args.count("--no-health"), check = args.count("--check") > 0;
  if (check && !health) {
    std::fprintf(stderr, "gf_info: --check needs the health section; drop --no-health\n%s", kUsage);
    return 2;
  }
  const char* path = args.positional[0].c_str();
  try {
    const GFModel m = load_model(path);
    const Provenance& p = m.provenance;
    std::printf("model file      %s (format version %d, valid: checksums and mesh hash verified)\n", path,
                p.format_version);
    std::printf("method          %s\n", p.method.c_str());
    std::printf("source          %s\n", p.source.c_str());
    std::printf("details         %s\n", p.details.c_str());
    std::printf("written by      deformable_gf %s at %s\n", p.tool_version.c_str(), p.created_utc.c_str());
    std::printf("mesh hash       %s\n", p.mesh_hash.c_str());
    std::printf("vertices        %d (%zu free, %zu fixed), %d triangles\n", m.num_vertices(), m.free.size(),
                m.fixed.size(), m.mesh.num_faces());
    std::printf("length scale    %g m\n", m.length_scale_m);
    const Eigen::Vector3d lo = m.length_scale_m * m.mesh.vertices.rowwise().minCoeff();
    const Eigen::Vector3d hi = m.length_scale_m * m.mesh.vertices.rowwise().maxCoeff();
    std::printf("bounding box    x [%.6g, %.6g]  y [%.6g, %.6g]  z [%.6g, %.6g] m\n", lo.x(), hi.x(), lo.y(), hi.y(),
                lo.z(), hi.z());
    if (!m.vertex_level.empty())
      std::printf("levels          0..%d (Loop hierarchy: constraint levels)\n",
                  *std::max_element(m.vertex_level.begin(), m.vertex_level.end()));
    std::printf("Poisson ratio   %g (GFs for unit shear modulus)\n", m.poisson_ratio);
    std::printf("GF storage      %s; Xi_pp %ldx%ld, Xi_up %ldx%ld\n",
                m.xi_pp.precision() == GFPrecision::Float32 ? "float32" : "float64", (long)m.xi_pp.rows(),
                (long)m.xi_pp.cols(), (long)m.xi_up.rows(), (long)m.xi_up.cols());
    const int hier_level = m.column_level.empty() ? -1 : *std::max_element(m.column_level.begin(), m.column_level.end());
    if (hier_level >= 0)
      std::printf("GF columns      %zu hierarchical GFs (thesis 3.5) of constraint level %d, for %zu free vertices\n",
                  m.columns.size(), hier_level, m.free.size());
    else if (m.columns.empty()) std::printf("GF columns      all %zu free vertices\n", m.free.size());
    else std::printf("GF columns      %zu of %zu free vertices (contactable subset)\n", m.columns.size(), m.free.size());
    if (m.measured()) {  // thesis 6.2: estimated from probing (gf_estimate)
      int count[3] = {0, 0, 0};
      for (int o : m.column_origin) ++count[o];
      std::vector<double> known;
      for (Eigen::Index c = 0; c < m.column_uncertainty.size(); ++c)
        if (m.column_uncertainty(c) >= 0) known.push_back(m.column_uncertainty(c));
      std::sort(known.begin(), known.end());
      std::printf("measured        %d vertices pressed in 3 directions, %d in fewer (only those responses), "
                  "%d odd vertices inferred (thesis 6.2); not reciprocal (LU path)\n",
                  count[0], count[1], count[2]);
      if (known.empty())
        std::printf("uncertainty     unknown (no redundant presses)\n");
      else
        std::printf("uncertainty     per GF column: median %.3g, largest %.3g (model units); %zu of %ld columns unknown\n",
                    known[known.size() / 2], known.back(), static_cast<size_t>(m.column_uncertainty.size()) - known.size(),
                    static_cast<long>(m.column_uncertainty.size()));
    }
    if (m.wavelet) {
      const WaveletGF& w = *m.wavelet;
      const int nc = static_cast<int>(m.columns.empty() ? m.free.size() : m.columns.size());
      std::printf("wavelet GFs     %s, eps %g%s, %d levels, %zu + %zu domains; Xi_pp %lld nonzero 3x3 blocks "
                  "of %lld (compression %.2f), Xi_up %lld\n",
                  wavelet_name(w.options.wavelet).c_str(), w.options.epsilon,
                  w.options.threshold_base ? " (base level thresholded)" : " (base level kept)", w.levels,
                  w.domains_pp.size(), w.domains_up.size(), static_cast<long long>(w.pp.nnz()),
                  static_cast<long long>(w.pp.block_rows) * nc, compression_ratio(w, nc),
                  static_cast<long long>(w.up.nnz()));
    } else {
      std::printf("wavelet GFs     none (dense)\n");
    }
    std::printf("body force      %s\n", m.has_gravity() ? "gravity response stored (eq. 2.19)" : "none");
    if (health) {
      ModelHealth h;
      try {
        h = model_health(m, health_opt);
      } catch (const std::exception& e) {  // the model is valid; its measurement failed
        std::fprintf(stderr, "gf_info: %s\n", e.what());
        return 1;
      }
      std::printf("%s", health_report(h).c_str());
      if (check && h.verdict == HealthVerdict::Indefinite) return 3;
    } else {
      std::printf("health          not measured (--no-health)\n");
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gf_info: invalid model: %s\n", e.what());
    return 1;
  }
}
