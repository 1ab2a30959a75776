#include "deformable_gf/model/gf_model.h"

#include <openssl/evp.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#ifndef DEFORMABLE_GF_VERSION
#define DEFORMABLE_GF_VERSION "unknown"
#endif

namespace deformable_gf {

const char* tool_version() { return DEFORMABLE_GF_VERSION; }

std::vector<int> GFModel::column_positions() const {
  std::vector<int> out;
  for (size_t f = 0; f < free.size(); ++f)
    if (has_column(free[f])) out.push_back(static_cast<int>(f));
  return out;
}

void derive_indices(GFModel& m) {
  const int n = m.num_vertices();
  m.free_index_.assign(n, -1);
  m.fixed_index_.assign(n, -1);
  for (size_t i = 0; i < m.free.size(); ++i)
    if (m.free[i] >= 0 && m.free[i] < n) m.free_index_[m.free[i]] = static_cast<int>(i);
  for (size_t i = 0; i < m.fixed.size(); ++i)
    if (m.fixed[i] >= 0 && m.fixed[i] < n) m.fixed_index_[m.fixed[i]] = static_cast<int>(i);
  m.column_mask_.assign(n, m.columns.empty() ? 1 : 0);
  for (int v : m.columns)
    if (v >= 0 && v < n) m.column_mask_[v] = 1;
}

GFModel build_model(GFModel draft) {
  derive_indices(draft);
  const std::string problem = draft.validate();
  if (!problem.empty()) throw std::invalid_argument("invalid GF model: " + problem);
  return draft;
}

std::shared_ptr<const GFModel> share_model(GFModel draft) {
  return std::make_shared<const GFModel>(build_model(std::move(draft)));
}

std::string GFModel::validate() const {
  std::ostringstream m;
  const int n = num_vertices();
  if (n == 0) return "model has no vertices";
  if (fixed.empty())
    return "model has an empty fixed region: the reference problem needs at least one "
           "displacement constraint (thesis 2.1.3)";
  if (!vertex_level.empty()) {
    if (vertex_level.size() != static_cast<size_t>(n)) return "vertex_level does not have one entry per vertex";
    for (int l : vertex_level)
      if (l < 0 || l > 30) return "vertex_level has a level outside 0..30";
  }
  if (fixed.size() + free.size() != static_cast<size_t>(n)) {
    m << "fixed (" << fixed.size() << ") and free (" << free.size()
      << ") vertex sets do not partition the " << n << " vertices";
    return m.str();
  }
  std::vector<int> seen(n, 0);
  for (int v : fixed) {
    if (v < 0 || v >= n || seen[v]++) return "fixed vertex list has an invalid or repeated id";
  }
  for (int v : free) {
    if (v < 0 || v >= n || seen[v]) return "free vertex list overlaps the fixed list or repeats";
    seen[v] = 2;  // marks free vertices for the column check
  }
  for (size_t i = 0; i < columns.size(); ++i)
    if (columns[i] < 0 || columns[i] >= n || seen[columns[i]] != 2 || (i && columns[i] <= columns[i - 1]))
      return "GF column list is not a sorted list of free vertices";
  if (!column_level.empty()) {
    if (column_level.size() != static_cast<size_t>(n)) return "column_level does not have one entry per vertex";
    for (int v = 0; v < n; ++v) {
      const int l = column_level[v];
      if (l < -1 || l > 30) return "column_level has a level outside -1..30";
      if (l >= 0 && !vertex_level.empty() && l < vertex_level[v])
        return "column_level of vertex " + std::to_string(v) + " is coarser than the vertex's own level";
      const bool listed = columns.empty() ? (seen[v] == 2) : std::binary_search(columns.begin(), columns.end(), v);
      if ((l >= 0) != listed) return "column_level and the GF column list disagree at vertex " + std::to_string(v);
    }
  }
  // the derived indices (derive_indices) must describe this partition: solvers index with them
  if (free_index_.size() != static_cast<size_t>(n) || fixed_index_.size() != static_cast<size_t>(n) ||
      column_mask_.size() != static_cast<size_t>(n))
    return "derived vertex indices are missing or stale (build the model with build_model)";
  for (int v = 0; v < n; ++v) {
    const int fi = free_index_[v], xi = fixed_index_[v];
    const bool is_free_v = seen[v] == 2;
    if ((is_free_v ? fi < 0 || fi >= static_cast<int>(free.size()) || free[fi] != v : fi != -1) ||
        (is_free_v ? xi != -1 : xi < 0 || xi >= static_cast<int>(fixed.size()) || fixed[xi] != v))
      return "derived vertex indices disagree with the fixed/free lists at vertex " + std::to_string(v) +
             " (build the model with build_model)";
    const bool col = columns.empty() || std::binary_search(columns.begin(), columns.end(), v);
    if (is_free_v && (column_mask_[v] != 0) != col)
      return "derived column mask disagrees with the GF column list at vertex " + std::to_string(v) +
             " (build the model with build_model)";
  }
  if (areas.size() != n) return "areas has the wrong length";
  if (!(areas.array() > 0).all()) return "a nodal area is not positive";
  if (!(length_scale_m > 0)) return "length scale is not positive";
  if (!(poisson_ratio > -1.0 && poisson_ratio < 0.5)) return "Poisson's ratio outside (-1, 0.5)";
  const Eigen::Index np = 3 * static_cast<Eigen::Index>(free.size());
  const Eigen::Index nu = 3 * static_cast<Eigen::Index>(fixed.size());
  const bool wavelet_only = wavelet && xi_pp.cols() == 0 && xi_up.cols() == 0;  // attach_wavelet_gf
  if (!wavelet_only && (xi_pp.rows() != np || xi_pp.cols() != np)) {
    m << "Xi_pp is " << xi_pp.rows() << "x" << xi_pp.cols() << ", expected " << np << "x" << np;
    return m.str();
  }
  if (!wavelet_only && (xi_up.rows() != nu || xi_up.cols() != np)) {
    m << "Xi_up is " << xi_up.rows() << "x" << xi_up.cols() << ", expected " << nu << "x" << np;
    return m.str();
  }
  if (xi_pu.cols() || xi_uu.cols()) {
    if (xi_pu.rows() != np || xi_pu.cols() != nu || xi_uu.rows() != nu || xi_uu.cols() != nu)
      return "fixed-vertex columns Xi_pu / Xi_uu have the wrong shape";
  }
  if (gravity_pp.size() || gravity_up.size()) {
    if (gravity_pp.rows() != np || gravity_pp.cols() != 3 || gravity_up.rows() != nu || gravity_up.cols() != 3)
      return "gravity response blocks have the wrong shape";
    if (!gravity_pp.allFinite() || !gravity_up.allFinite()) return "gravity response is not finite";
  }
  if (!column_origin.empty() || column_uncertainty.size()) {  // measured models (thesis 6.2)
    const size_t nc = columns.empty() ? free.size() : columns.size();
    if (column_origin.size() != nc || static_cast<size_t>(column_uncertainty.size()) != 3 * nc)
      return "measured column origins / uncertainties do not have one entry per GF column vertex / column";
    for (int o : column_origin)
      if (o < 0 || o > static_cast<int>(MeasuredColumnOrigin::Inferred)) return "measured column origin outside 0..2";
    for (Eigen::Index c = 0; c < column_uncertainty.size(); ++c)
      if (!(std::isfinite(column_uncertainty(c)) && column_uncertainty(c) >= 0) && column_uncertainty(c) != -1)
        return "measured column uncertainty is neither >= 0 nor -1 (unknown)";
  }
  return {};
}

std::string mesh_hash(const TriangleMesh& mesh, const std::vector<int>& fixed) {
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr);
  const int32_t counts[3] = {mesh.num_vertices(), mesh.num_faces(), static_cast<int32_t>(fixed.size())};
  EVP_DigestUpdate(ctx, counts, sizeof(counts));
  EVP_DigestUpdate(ctx, mesh.vertices.data(), sizeof(double) * mesh.vertices.size());
  EVP_DigestUpdate(ctx, mesh.faces.data(), sizeof(int) * mesh.faces.size());
  EVP_DigestUpdate(ctx, fixed.data(), sizeof(int) * fixed.size());
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned len = 0;
  EVP_DigestFinal_ex(ctx, digest, &len);
  EVP_MD_CTX_free(ctx);
  std::ostringstream hex;
  for (unsigned i = 0; i < len; ++i) hex << std::hex << std::setw(2) << std::setfill('0') << int(digest[i]);
  return hex.str();
}

}  // namespace deformable_gf
