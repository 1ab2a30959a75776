// The /wavelet group of wavelet-compressed model files (docs/file_format.md, "Wavelet GFs").
#include "model_layout.h"

#include "deformable_gf/mesh/subdivision_connectivity.h"
#include "deformable_gf/multires/wavelet_gf.h"

#include <algorithm>
#include <cmath>

namespace deformable_gf {

SubdivisionHierarchy model_hierarchy(const GFModel& m) {
  try {
    return recover_subdivision_hierarchy(m.mesh, 1);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("wavelet GFs need a mesh with subdivision connectivity (use gf_remesh first): ") +
                                e.what());
  }
}

namespace layout {
namespace {

void write_domains(h5::Writer& w, const std::string& prefix, const std::vector<std::vector<int>>& domains) {
  std::vector<int32_t> sizes, verts;
  for (const auto& d : domains) {
    sizes.push_back(static_cast<int32_t>(d.size()));
    verts.insert(verts.end(), d.begin(), d.end());
  }
  w.dataset((prefix + "_domain_sizes").c_str(), H5T_STD_I32LE, H5T_NATIVE_INT32, sizes.data(), sizes.size(), 0,
            sizeof(int32_t));
  w.dataset((prefix + "_domain_vertices").c_str(), H5T_STD_I32LE, H5T_NATIVE_INT32, verts.data(), verts.size(), 0,
            sizeof(int32_t));
}

void write_columns(h5::Writer& w, const std::string& prefix, const SparseBlockColumns& c) {
  w.dataset((prefix + "_col_ptr").c_str(), H5T_STD_I64LE, H5T_NATIVE_INT64, c.col_ptr.data(), c.col_ptr.size(), 0,
            sizeof(int64_t));
  w.dataset((prefix + "_rows").c_str(), H5T_STD_I32LE, H5T_NATIVE_INT32, c.row.data(), c.row.size(), 0,
            sizeof(int32_t));
  w.dataset((prefix + "_blocks").c_str(), H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, c.blocks.data(), c.row.size(), 9,
            sizeof(float));
}

std::vector<std::vector<int>> read_domains(const h5::Reader& r, hid_t file, const std::string& prefix,
                                           const std::vector<int>& expected) {
  const std::string sn = prefix + "_domain_sizes", vn = prefix + "_domain_vertices";
  const size_t nd = dataset_rows(r, file, sn.c_str()), nv = dataset_rows(r, file, vn.c_str());
  std::vector<int32_t> sizes(nd), verts(nv);
  r.dataset(sn.c_str(), H5T_NATIVE_INT32, sizes.data(), nd, 0, sizeof(int32_t));
  r.dataset(vn.c_str(), H5T_NATIVE_INT32, verts.data(), nv, 0, sizeof(int32_t));
  std::vector<std::vector<int>> out;
  size_t at = 0;
  for (int32_t s : sizes) {
    if (s < 0 || at + s > nv) r.fail(sn + " does not add up to the length of " + vn);
    out.emplace_back(verts.begin() + at, verts.begin() + at + s);
    at += s;
  }
  std::vector<int> all(verts.begin(), verts.end());
  std::sort(all.begin(), all.end());
  if (at != nv || all != expected) r.fail(vn + " is not a partition of the " + prefix.substr(prefix.rfind('/') + 1) +
                                          " vertex set of /rbvp");
  return out;
}

SparseBlockColumns read_columns(const h5::Reader& r, hid_t file, const std::string& prefix, int cols, int block_rows) {
  SparseBlockColumns c;
  c.block_rows = block_rows;
  const std::string pn = prefix + "_col_ptr", rn = prefix + "_rows", bn = prefix + "_blocks";
  if (dataset_rows(r, file, pn.c_str()) != static_cast<size_t>(cols) + 1)
    r.fail(pn + " does not have one entry per free vertex plus one");
  c.col_ptr.resize(cols + 1);
  r.dataset(pn.c_str(), H5T_NATIVE_INT64, c.col_ptr.data(), cols + 1, 0, sizeof(int64_t));
  const size_t nnz = dataset_rows(r, file, rn.c_str());
  if (c.col_ptr.front() != 0 || c.col_ptr.back() != static_cast<int64_t>(nnz))
    r.fail(pn + " does not span the " + std::to_string(nnz) + " stored blocks");
  c.row.resize(nnz);
  c.blocks.resize(9 * nnz);
  r.dataset(rn.c_str(), H5T_NATIVE_INT32, c.row.data(), nnz, 0, sizeof(int32_t));
  r.dataset(bn.c_str(), H5T_NATIVE_FLOAT, c.blocks.data(), nnz, 9, sizeof(float));
  for (int j = 0; j < cols; ++j) {
    if (c.col_ptr[j + 1] < c.col_ptr[j]) r.fail(pn + " is not ascending");
    for (int64_t k = c.col_ptr[j]; k < c.col_ptr[j + 1]; ++k)
      if (c.row[k] < 0 || c.row[k] >= block_rows || (k > c.col_ptr[j] && c.row[k] <= c.row[k - 1]))
        r.fail(rn + " of column " + std::to_string(j) + " is not an ascending list of block rows below " +
               std::to_string(block_rows));
  }
  for (float v : c.blocks)
    if (!std::isfinite(v)) r.fail(bn + " holds a non-finite value");
  return c;
}

}  // namespace

void write_wavelet_gf(h5::Writer& w, const WaveletGF& gf) {
  w.group("/wavelet");
  write_domains(w, "/wavelet/pp", gf.domains_pp);
  write_domains(w, "/wavelet/up", gf.domains_up);
  write_columns(w, "/wavelet/pp", gf.pp);
  write_columns(w, "/wavelet/up", gf.up);
  const int32_t params_i[3] = {gf.options.wavelet.basis == WaveletBasis::Butterfly ? 1 : 0,
                               gf.options.wavelet.lifted ? 1 : 0, gf.options.threshold_base ? 1 : 0};
  w.dataset("/wavelet/options", H5T_STD_I32LE, H5T_NATIVE_INT32, params_i, 3, 0, sizeof(int32_t));
  const double params_d[2] = {gf.options.epsilon, static_cast<double>(gf.levels)};
  w.dataset("/wavelet/epsilon_levels", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, params_d, 2, 0, sizeof(double));
}

std::shared_ptr<WaveletGF> read_wavelet_gf(const h5::Reader& r, hid_t file, const GFModel& m) {
  if (H5Lexists(file, "/wavelet", H5P_DEFAULT) <= 0) r.fail("wavelet model file without the /wavelet group");
  auto gf = std::make_shared<WaveletGF>();
  int32_t opt[3];
  double ed[2];
  r.dataset("/wavelet/options", H5T_NATIVE_INT32, opt, 3, 0, sizeof(int32_t));
  r.dataset("/wavelet/epsilon_levels", H5T_NATIVE_DOUBLE, ed, 2, 0, sizeof(double));
  if (opt[0] < 0 || opt[0] > 1 || opt[1] < 0 || opt[1] > 1 || opt[2] < 0 || opt[2] > 1)
    r.fail("/wavelet/options holds an unknown basis or flag");
  if (!(ed[0] > 0 && ed[0] < 1)) r.fail("/wavelet/epsilon_levels: epsilon outside (0, 1)");
  gf->options.wavelet.basis = opt[0] ? WaveletBasis::Butterfly : WaveletBasis::Linear;
  gf->options.wavelet.lifted = opt[1] != 0;
  gf->options.threshold_base = opt[2] != 0;
  gf->options.epsilon = ed[0];
  gf->levels = static_cast<int>(ed[1]);
  gf->domains_pp = read_domains(r, file, "/wavelet/pp", m.free);
  gf->domains_up = read_domains(r, file, "/wavelet/up", m.fixed);
  const int np = static_cast<int>(m.free.size()), nu = static_cast<int>(m.fixed.size());
  gf->pp = read_columns(r, file, "/wavelet/pp", np, np);
  gf->up = read_columns(r, file, "/wavelet/up", np, nu);
  return gf;
}

}  // namespace layout
}  // namespace deformable_gf
