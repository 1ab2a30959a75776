// gf_info: what a GF model file holds; exits non-zero if it is not a valid model.
#include <algorithm>
#include <cstdio>
#include <random>

#include "deformable_gf/io/model_file.h"
#include "deformable_gf/multires/wavelet_gf.h"

using namespace deformable_gf;

int main(int argc, char** argv) {
  if (argc != 2 || std::string(argv[1]) == "--help") {
    std::fprintf(stderr, "usage: gf_info MODEL_FILE\n");
    return 2;
  }
  try {
    const GFModel m = load_model(argv[1]);
    const Provenance& p = m.provenance;
    std::printf("model file      %s (format version %d, valid: checksums and mesh hash verified)\n", argv[1],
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
    if (hier_level >= 0) return 0;  // hierarchical columns are not reciprocal: nothing to sample
    // Maxwell-Betti reciprocity on sampled blocks: Xi_ij / a_j = (Xi_ji / a_i)^T, over
    // pairs of vertices that both have GF columns.
    const std::vector<int>& cols = m.columns.empty() ? m.free : m.columns;
    std::mt19937 rng(1);
    std::uniform_int_distribution<int> pick(0, static_cast<int>(cols.size()) - 1);
    double num = 0, den = 0;
    for (int s = 0; s < 500; ++s) {
      const int i = m.free_index[cols[pick(rng)]], j = m.free_index[cols[pick(rng)]];
      const std::vector<Eigen::Index> ri = {3 * i, 3 * i + 1, 3 * i + 2}, rj = {3 * j, 3 * j + 1, 3 * j + 2};
      const Eigen::MatrixXd a = m.xi_pp.gather(ri, rj) / m.areas(m.free[j]);
      const Eigen::MatrixXd b = m.xi_pp.gather(rj, ri).transpose() / m.areas(m.free[i]);
      num = std::max(num, (a - b).norm());
      den = std::max(den, a.norm());
    }
    std::printf("reciprocity     max |Xi_ij/a_j - (Xi_ji/a_i)^T| / max |Xi_ij/a_j| = %.2e (500 sampled pairs)\n",
                den > 0 ? num / den : 0.0);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gf_info: invalid model: %s\n", e.what());
    return 1;
  }
}
