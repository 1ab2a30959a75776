#include "deformable_gf/io/model_file.h"

#include "model_layout.h"

#include "deformable_gf/multires/wavelet_gf.h"

#include <hdf5.h>
#include <zlib.h>

#include <cerrno>
#include <cstdio>
#include <functional>
#include <sstream>

#include "deformable_gf/common/atomic_file.h"
#include <vector>

namespace deformable_gf {
namespace {

using namespace h5;

std::vector<int32_t> to_i32(const std::vector<int>& v) { return {v.begin(), v.end()}; }

std::vector<int> iota(size_t n) {
  std::vector<int> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = static_cast<int>(i);
  return v;
}

// Positions in `free` of the stored column vertices (all of them when columns is empty).
std::vector<int> column_positions(const GFModel& m) {
  std::vector<int> pos;
  for (int v : layout::stored_columns(m)) pos.push_back(m.free_index().at(v));
  return pos;
}

// Reads the stored columns into a rows x 3|free| matrix (columns not stored stay zero).
template <class Scalar>
GFMatrix read_gf_as(const Reader& r, const char* name, Eigen::Index rows, const std::vector<Eigen::Index>& cols,
                    Eigen::Index total_cols, hid_t mem_type) {
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> sub(rows, cols.size());
  r.dataset(name, mem_type, sub.data(), cols.size(), rows, sizeof(Scalar));
  if (static_cast<Eigen::Index>(cols.size()) == total_cols) return GFMatrix(std::move(sub));
  return GFMatrix::with_columns(std::move(sub), cols, total_cols);  // only the stored columns in memory
}

GFMatrix read_gf(const Reader& r, const char* name, Eigen::Index rows, const std::vector<Eigen::Index>& cols,
                 Eigen::Index total_cols, GFPrecision precision) {
  return precision == GFPrecision::Float32 ? read_gf_as<float>(r, name, rows, cols, total_cols, H5T_NATIVE_FLOAT)
                                           : read_gf_as<double>(r, name, rows, cols, total_cols, H5T_NATIVE_DOUBLE);
}

struct SilenceHdf5 {
  SilenceHdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};

}  // namespace

namespace layout {

void write_gf(Writer& w, const char* name, const GFMatrix& m, const std::vector<Eigen::Index>& cols) {
  // Dataset row r holds stored GF column r: a column-major buffer is written as is.
  std::visit(
      [&](const auto& mat) {
        using Scalar = typename std::decay_t<decltype(mat)>::Scalar;
        const bool is_f = std::is_same_v<Scalar, float>;
        std::vector<Eigen::Index> at(cols.size());  // storage columns of the logical ones
        for (size_t c = 0; c < cols.size(); ++c) {
          at[c] = m.slot(cols[c]);
          if (at[c] < 0) throw ModelFileError(std::string("cannot write '") + name + "': a listed column is not stored");
        }
        const bool all = static_cast<Eigen::Index>(cols.size()) == mat.cols() && m.all_columns_stored();
        const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> sub = all ? mat : mat(Eigen::all, at);
        w.dataset(name, is_f ? H5T_IEEE_F32LE : H5T_IEEE_F64LE, is_f ? H5T_NATIVE_FLOAT : H5T_NATIVE_DOUBLE,
                  sub.data(), sub.cols(), sub.rows(), sizeof(Scalar));
      },
      m.data());
}

namespace {

const char* const kKindNames[] = {"point", "wavelet", "hierarchical"};
// Version 7: 1 when the GFs satisfy Maxwell-Betti reciprocity exactly (GFModel::reciprocal_gf).
const char* const kReciprocalAttr = "reciprocal_gf";
// Root attributes under root_crc32, by type.
const char* const kRootStrings[] = {"format", "gf_columns", "method", "mesh_hash", "tool_version",
                                    "created_utc", "source", "details", "gf_precision"};
const char* const kRootDoubles[] = {"length_scale_m", "poisson_ratio", "reference_shear_modulus"};
// Optional objects: their presence changes what the file says (levels, moving supports,
// body force, how the columns are stored).
const char* const kRootObjects[] = {"/mesh/vertex_level", "/gf/columns", "/gf/column_level", "/gf/xi_pp",
                                    "/gf/xi_up", "/gf/xi_pu", "/gf/xi_uu", "/gf/gravity_pp",
                                    "/gf/gravity_up", "/wavelet"};

}  // namespace

ColumnKind column_kind(const Reader& r, hid_t file, int version) {
  if (version < 6)
    return version == kCompressedModelFormatVersion     ? ColumnKind::Wavelet
           : version == kHierarchicalModelFormatVersion ? ColumnKind::Hierarchical
                                                        : ColumnKind::Point;
  const std::string k = r.attr_string(file, "gf_columns");
  for (int i = 0; i < 3; ++i)
    if (k == kKindNames[i]) return static_cast<ColumnKind>(i);
  r.fail("unknown gf_columns '" + k + "' (point, wavelet or hierarchical)");
}

std::string root_record(const Reader& r, hid_t file) {
  std::ostringstream s;
  const int version = r.attr_scalar<int32_t>(file, "format_version", H5T_NATIVE_INT32);
  s << "format_version=" << version << "\n";
  if (version >= 7) s << kReciprocalAttr << "=" << r.attr_scalar<int32_t>(file, kReciprocalAttr, H5T_NATIVE_INT32) << "\n";
  for (const char* a : kRootStrings) {
    const std::string v = r.attr_string(file, a);
    s << a << "[" << v.size() << "]=" << v << "\n";
  }
  char buf[64];
  for (const char* a : kRootDoubles) {
    std::snprintf(buf, sizeof(buf), "%a", r.attr_scalar<double>(file, a, H5T_NATIVE_DOUBLE));
    s << a << "=" << buf << "\n";
  }
  for (const char* o : kRootObjects) s << o << (H5Lexists(file, o, H5P_DEFAULT) > 0 ? "=present\n" : "=absent\n");
  return s.str();
}

void write_root_crc(Writer& w, hid_t file, const std::string& path) {
  const std::string rec = root_record(Reader(file, path), file);
  if (H5Aexists(file, kRootCrcAttr) > 0) H5Adelete(file, kRootCrcAttr);  // a resumed checkpoint
  w.attr_scalar<uint32_t>(file, kRootCrcAttr, H5T_STD_U32LE, crc_of(rec.data(), rec.size()));
}

void check_root_crc(const Reader& r, hid_t file) {
  const std::string rec = root_record(r, file);
  if (r.attr_scalar<uint32_t>(file, kRootCrcAttr, H5T_NATIVE_UINT32) != crc_of(rec.data(), rec.size()))
    r.fail("checksum mismatch in the root attributes (length scale, Poisson's ratio, method, precision, ...) "
           "or in which datasets exist: the file is corrupted");
}

void write_metadata(Writer& w, hid_t file, const GFModel& model, GFPrecision precision) {
  w.attr_string(file, "format", kFormatTag);
  w.attr_scalar<int32_t>(file, "format_version", H5T_STD_I32LE, kModelFormatVersion);
  w.attr_string(file, "gf_columns", kKindNames[static_cast<int>(model.wavelet                ? ColumnKind::Wavelet
                                                                : model.column_level.empty() ? ColumnKind::Point
                                                                                             : ColumnKind::Hierarchical)]);
  w.attr_string(file, "method", model.provenance.method);
  w.attr_scalar<int32_t>(file, kReciprocalAttr, H5T_STD_I32LE, model.reciprocal_gf ? 1 : 0);
  w.attr_string(file, "mesh_hash", model.provenance.mesh_hash);
  w.attr_string(file, "tool_version", model.provenance.tool_version);
  w.attr_string(file, "created_utc", model.provenance.created_utc);
  w.attr_string(file, "source", model.provenance.source);
  w.attr_string(file, "details", model.provenance.details);
  w.attr_scalar<double>(file, "length_scale_m", H5T_IEEE_F64LE, model.length_scale_m);
  w.attr_scalar<double>(file, "poisson_ratio", H5T_IEEE_F64LE, model.poisson_ratio);
  w.attr_scalar<double>(file, "reference_shear_modulus", H5T_IEEE_F64LE, 1.0);
  w.attr_string(file, "gf_precision", precision == GFPrecision::Float32 ? "float32" : "float64");
  w.group("/mesh");
  w.group("/rbvp");
  w.group("/gf");
  w.dataset("/mesh/vertices", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, model.mesh.vertices.data(),
            model.mesh.vertices.cols(), 3, sizeof(double));
  const Eigen::Matrix<int32_t, 3, Eigen::Dynamic> faces = model.mesh.faces.cast<int32_t>();
  w.dataset("/mesh/faces", H5T_STD_I32LE, H5T_NATIVE_INT32, faces.data(), faces.cols(), 3, sizeof(int32_t));
  if (!model.vertex_level.empty()) {  // optional: readers without it see one level
    const auto lv = to_i32(model.vertex_level);
    w.dataset("/mesh/vertex_level", H5T_STD_I32LE, H5T_NATIVE_INT32, lv.data(), lv.size(), 0, sizeof(int32_t));
  }
  const auto fixed = to_i32(model.fixed), free = to_i32(model.free), cols = to_i32(stored_columns(model));
  w.dataset("/rbvp/fixed", H5T_STD_I32LE, H5T_NATIVE_INT32, fixed.data(), fixed.size(), 0, sizeof(int32_t));
  w.dataset("/rbvp/free", H5T_STD_I32LE, H5T_NATIVE_INT32, free.data(), free.size(), 0, sizeof(int32_t));
  w.dataset("/rbvp/areas", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, model.areas.data(), model.areas.size(), 0,
            sizeof(double));
  w.dataset("/gf/columns", H5T_STD_I32LE, H5T_NATIVE_INT32, cols.data(), cols.size(), 0, sizeof(int32_t));
  if (!model.column_level.empty()) {  // hierarchical GF columns (version 5)
    const auto cl = to_i32(model.column_level);
    w.dataset("/gf/column_level", H5T_STD_I32LE, H5T_NATIVE_INT32, cl.data(), cl.size(), 0, sizeof(int32_t));
  }
}

size_t dataset_rows(const Reader& r, hid_t file, const char* name) {
  if (H5Lexists(file, name, H5P_DEFAULT) <= 0) r.fail(std::string("missing dataset '") + name + "'");
  H5Handle d(H5Dopen2(file, name, H5P_DEFAULT), H5Dclose);
  H5Handle s(H5Dget_space(d), H5Sclose);
  hsize_t dims[2] = {0, 0};
  H5Sget_simple_extent_dims(s, dims, nullptr);
  return dims[0];
}

GFPrecision read_metadata(const Reader& r, hid_t file, GFModel& m, ColumnKind* kind_out) {
  if (!r.has_attr(file, "format") || r.attr_string(file, "format") != kFormatTag)
    r.fail("not a deformable_gf GF model (no 'format' tag \"" + std::string(kFormatTag) + "\")");
  const int version = r.attr_scalar<int32_t>(file, "format_version", H5T_NATIVE_INT32);
  if (version < kOldestReadableModelFormatVersion || version > kNewestReadableModelFormatVersion)
    r.fail("format version " + std::to_string(version) + " is not supported; this build (" +
           tool_version() + ") reads versions " + std::to_string(kOldestReadableModelFormatVersion) + " to " +
           std::to_string(kNewestReadableModelFormatVersion) + " (6: root attributes under a checksum; 7: the declared reciprocity); recompute the model with this build's gf_precompute");
  m.provenance.format_version = version;
  const ColumnKind kind = column_kind(r, file, version);
  if (kind_out) *kind_out = kind;
  m.provenance.method = r.attr_string(file, "method");
  // version 7 records what the precompute declared; older files meant it by their method
  m.reciprocal_gf = version >= 7 ? r.attr_scalar<int32_t>(file, kReciprocalAttr, H5T_NATIVE_INT32) != 0
                                 : m.provenance.method == "fem";
  m.provenance.mesh_hash = r.attr_string(file, "mesh_hash");
  m.provenance.tool_version = r.attr_string(file, "tool_version");
  m.provenance.created_utc = r.attr_string(file, "created_utc");
  m.provenance.source = r.attr_string(file, "source");
  m.provenance.details = r.attr_string(file, "details");
  m.length_scale_m = r.attr_scalar<double>(file, "length_scale_m", H5T_NATIVE_DOUBLE);
  m.poisson_ratio = r.attr_scalar<double>(file, "poisson_ratio", H5T_NATIVE_DOUBLE);
  // GFs are for G = 1 in every version; a file saying otherwise would be misread
  if (r.has_attr(file, "reference_shear_modulus") &&
      r.attr_scalar<double>(file, "reference_shear_modulus", H5T_NATIVE_DOUBLE) != 1.0)
    r.fail("reference_shear_modulus is not 1");
  const std::string prec = r.attr_string(file, "gf_precision");
  if (prec != "float32" && prec != "float64") r.fail("unknown gf_precision '" + prec + "'");
  if (H5Lexists(file, "/mesh", H5P_DEFAULT) <= 0 || H5Lexists(file, "/rbvp", H5P_DEFAULT) <= 0 ||
      H5Lexists(file, "/gf", H5P_DEFAULT) <= 0)
    r.fail("missing group /mesh, /rbvp or /gf");
  const size_t n = dataset_rows(r, file, "/mesh/vertices"), nf = dataset_rows(r, file, "/mesh/faces");
  const size_t nu = dataset_rows(r, file, "/rbvp/fixed"), np = dataset_rows(r, file, "/rbvp/free");
  m.mesh.vertices.resize(3, n);
  r.dataset("/mesh/vertices", H5T_NATIVE_DOUBLE, m.mesh.vertices.data(), n, 3, sizeof(double));
  Eigen::Matrix<int32_t, 3, Eigen::Dynamic> faces(3, nf);
  r.dataset("/mesh/faces", H5T_NATIVE_INT32, faces.data(), nf, 3, sizeof(int32_t));
  m.mesh.faces = faces.cast<int>();
  if (H5Lexists(file, "/mesh/vertex_level", H5P_DEFAULT) > 0) {
    if (dataset_rows(r, file, "/mesh/vertex_level") != n) r.fail("/mesh/vertex_level does not have one entry per vertex");
    std::vector<int32_t> lv(n);
    r.dataset("/mesh/vertex_level", H5T_NATIVE_INT32, lv.data(), n, 0, sizeof(int32_t));
    m.vertex_level.assign(lv.begin(), lv.end());
  }
  std::vector<int32_t> fixed(nu), free(np);
  r.dataset("/rbvp/fixed", H5T_NATIVE_INT32, fixed.data(), nu, 0, sizeof(int32_t));
  r.dataset("/rbvp/free", H5T_NATIVE_INT32, free.data(), np, 0, sizeof(int32_t));
  m.fixed.assign(fixed.begin(), fixed.end());
  m.free.assign(free.begin(), free.end());
  m.areas.resize(n);
  r.dataset("/rbvp/areas", H5T_NATIVE_DOUBLE, m.areas.data(), n, 0, sizeof(double));
  m.columns.clear();
  if (version >= 3) {
    const size_t nc = dataset_rows(r, file, "/gf/columns");
    std::vector<int32_t> cols(nc);
    r.dataset("/gf/columns", H5T_NATIVE_INT32, cols.data(), nc, 0, sizeof(int32_t));
    if (cols.size() != m.free.size()) m.columns.assign(cols.begin(), cols.end());
  }
  m.column_level.clear();
  if (kind == ColumnKind::Hierarchical) {  // required there
    if (dataset_rows(r, file, "/gf/column_level") != n) r.fail("/gf/column_level does not have one entry per vertex");
    std::vector<int32_t> cl(n);
    r.dataset("/gf/column_level", H5T_NATIVE_INT32, cl.data(), n, 0, sizeof(int32_t));
    m.column_level.assign(cl.begin(), cl.end());
  }
  return prec == "float32" ? GFPrecision::Float32 : GFPrecision::Float64;
}

}  // namespace layout

void save_model(const GFModel& model, const std::string& path) {
  static SilenceHdf5 silence;
  const std::string problem = model.validate();
  if (!problem.empty()) throw ModelFileError("refusing to write invalid model to '" + path + "': " + problem);
  if (model.wavelet && !model.column_level.empty())  // no file version holds both yet
    throw ModelFileError("refusing to write '" + path +
                         "': wavelet compression of hierarchical GF columns is not supported; compress the point-GF model");
  write_atomically(path, [&](const std::string& tmp) {
    H5Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (file.id < 0) throw ModelFileError("cannot create model file '" + tmp + "'");
    Writer w(file, path);
    // compressed models: the precision of the dense blocks that remain (fixed-vertex columns)
    const GFPrecision precision = !model.wavelet ? model.xi_pp.precision()
                                  : model.has_fixed_columns() ? model.xi_pu.precision() : GFPrecision::Float32;
    layout::write_metadata(w, file, model, precision);
    if (model.wavelet) {  // sparse wavelet blocks instead of the dense columns
      layout::write_wavelet_gf(w, *model.wavelet);
    } else {
      // Only the stored columns (version 3): dataset row r is GF column r of the column list.
      const std::vector<Eigen::Index> cols = scalar_indices(column_positions(model));
      layout::write_gf(w, "/gf/xi_pp", model.xi_pp, cols);
      layout::write_gf(w, "/gf/xi_up", model.xi_up, cols);
    }
    if (model.has_fixed_columns()) {  // row r: response to the unit displacement of fixed DOF r
      layout::write_gf(w, "/gf/xi_pu", model.xi_pu, scalar_indices(iota(model.fixed.size())));
      layout::write_gf(w, "/gf/xi_uu", model.xi_uu, scalar_indices(iota(model.fixed.size())));
    }
    if (model.has_gravity()) {  // row k: response to the unit body force along axis k
      w.dataset("/gf/gravity_pp", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, model.gravity_pp.data(), 3,
                model.gravity_pp.rows(), sizeof(double));
      w.dataset("/gf/gravity_up", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, model.gravity_up.data(), 3,
                model.gravity_up.rows(), sizeof(double));
    }
    if (model.measured()) {  // optional for method "measured" (under root_crc32), so no presence line
      const auto origin = to_i32(model.column_origin);
      w.dataset("/gf/column_origin", H5T_STD_I32LE, H5T_NATIVE_INT32, origin.data(), origin.size(), 0, sizeof(int32_t));
      w.dataset("/gf/column_uncertainty", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, model.column_uncertainty.data(),
                model.column_uncertainty.size(), 0, sizeof(double));
    }
    layout::write_root_crc(w, file, path);
    close_written_file(file, path);
  });
}

ModelFileState model_file_state(const std::string& path) {
  static SilenceHdf5 silence;
  if (FILE* f = std::fopen(path.c_str(), "rb")) std::fclose(f);
  else return errno == ENOENT ? ModelFileState::Missing : ModelFileState::Other;
  if (H5Fis_hdf5(path.c_str()) <= 0) return ModelFileState::Other;
  H5Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (file.id < 0) return ModelFileState::Other;
  Reader r(file, path);
  if (!r.has_attr(file, "format")) return ModelFileState::Other;
  try {
    if (r.attr_string(file, "format") != layout::kFormatTag) return ModelFileState::Other;
  } catch (const ModelFileError&) {
    return ModelFileState::Other;
  }
  return r.has_attr(file, layout::kPartialAttr) ? ModelFileState::Partial : ModelFileState::Complete;
}

namespace {

// Measured models (method "measured", thesis 6.2) written by gf_estimate carry their
// column origins and uncertainties: both datasets or neither (a measured model made by
// other means), each under its own checksum; files of other methods have none.
void read_measured_columns(const Reader& r, hid_t file, GFModel& m) {
  const bool origin = H5Lexists(file, "/gf/column_origin", H5P_DEFAULT) > 0;
  const bool sigma = H5Lexists(file, "/gf/column_uncertainty", H5P_DEFAULT) > 0;
  if (!origin && !sigma) return;
  if (m.provenance.method != kMeasuredMethod)
    r.fail("has measured-column datasets (/gf/column_origin, /gf/column_uncertainty) but method '" +
           m.provenance.method + "'");
  if (!origin || !sigma) r.fail("has only one of /gf/column_origin and /gf/column_uncertainty");
  const size_t nc = layout::stored_columns(m).size();
  if (layout::dataset_rows(r, file, "/gf/column_origin") != nc ||
      layout::dataset_rows(r, file, "/gf/column_uncertainty") != 3 * nc)
    r.fail("/gf/column_origin or /gf/column_uncertainty does not have one entry per GF column vertex / column");
  std::vector<int32_t> o(nc);
  r.dataset("/gf/column_origin", H5T_NATIVE_INT32, o.data(), nc, 0, sizeof(int32_t));
  m.column_origin.assign(o.begin(), o.end());
  m.column_uncertainty.resize(3 * nc);
  r.dataset("/gf/column_uncertainty", H5T_NATIVE_DOUBLE, m.column_uncertainty.data(), 3 * nc, 0, sizeof(double));
}

}  // namespace

GFModel load_model(const std::string& path) { return load_model(path, LoadOptions{}); }

GFModel load_model(const std::string& path, const LoadOptions& options) {
  static SilenceHdf5 silence;
  if (FILE* f = std::fopen(path.c_str(), "rb")) std::fclose(f);
  else throw ModelFileError("model file '" + path + "' does not exist or cannot be read");
  if (H5Fis_hdf5(path.c_str()) <= 0)
    throw ModelFileError("model file '" + path + "' is not an HDF5 file (or is truncated)");
  H5Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (file.id < 0)
    throw ModelFileError("model file '" + path + "' cannot be opened by HDF5 (truncated or corrupted)");
  Reader r(file, path);
  if (r.has_attr(file, layout::kPartialAttr))
    r.fail("is a partial model (checkpoint or shard computing columns " +
           r.attr_string(file, layout::kPartialAttr) +
           "): rerun the same gf_precompute command to resume it, or join shards with gf_merge");
  GFModel m;
  layout::ColumnKind kind;
  const GFPrecision precision = layout::read_metadata(r, file, m, &kind);
  const std::string prec = precision == GFPrecision::Float32 ? "float32" : "float64";
  const int version = m.provenance.format_version;
  const size_t nu = m.fixed.size(), np = m.free.size();
  derive_indices(m);
  for (int v : m.columns)
    if (!m.is_free(v)) r.fail("GF column list names vertex " + std::to_string(v) + ", which is not free");
  std::shared_ptr<WaveletGF> wavelet;
  if (version >= 6) layout::check_root_crc(r, file);
  if (kind == layout::ColumnKind::Wavelet) {
    wavelet = layout::read_wavelet_gf(r, file, m);  // decompressed below, after the checks
  } else {
    for (const char* gf : {"/gf/xi_pp", "/gf/xi_up"}) {
      size_t size = 0;
      if (r.dataset_type_class_size(gf, size) != H5T_FLOAT ||
          size != (precision == GFPrecision::Float32 ? 4u : 8u))
        r.fail(std::string("dataset '") + gf + "' does not hold " + prec + " values");
    }
    const std::vector<Eigen::Index> cols = scalar_indices(column_positions(m));
    m.xi_pp = read_gf(r, "/gf/xi_pp", 3 * np, cols, 3 * np, precision);
    m.xi_up = read_gf(r, "/gf/xi_up", 3 * nu, cols, 3 * np, precision);
  }
  if (H5Lexists(file, "/gf/xi_pu", H5P_DEFAULT) > 0) {
    const std::vector<Eigen::Index> fcols = scalar_indices(iota(nu));
    m.xi_pu = read_gf(r, "/gf/xi_pu", 3 * np, fcols, 3 * nu, precision);
    m.xi_uu = read_gf(r, "/gf/xi_uu", 3 * nu, fcols, 3 * nu, precision);
  }
  const bool pp = H5Lexists(file, "/gf/gravity_pp", H5P_DEFAULT) > 0, up = H5Lexists(file, "/gf/gravity_up", H5P_DEFAULT) > 0;
  if (pp != up) r.fail("only one of /gf/gravity_pp and /gf/gravity_up is present");
  if (pp && version < 2) r.fail("version 1 files have no gravity datasets, but this one does");
  if (pp) {
    m.gravity_pp.resize(3 * np, 3);
    m.gravity_up.resize(3 * nu, 3);
    r.dataset("/gf/gravity_pp", H5T_NATIVE_DOUBLE, m.gravity_pp.data(), 3, 3 * np, sizeof(double));
    r.dataset("/gf/gravity_up", H5T_NATIVE_DOUBLE, m.gravity_up.data(), 3, 3 * nu, sizeof(double));
  }
  read_measured_columns(r, file, m);
  const std::string problem_mesh = check_closed_manifold(m.mesh);
  if (!problem_mesh.empty()) r.fail("stored mesh is invalid: " + problem_mesh);
  if (mesh_hash(m.mesh, m.fixed) != m.provenance.mesh_hash)
    r.fail("mesh hash does not match the stored mesh and support: the file is corrupted");
  if (wavelet) {
    try {
      m = options.decompress ? with_wavelet_gf(m, model_hierarchy(m), std::move(wavelet), precision)  // float32 unless fixed columns are float64
                             : attach_wavelet_gf(m, model_hierarchy(m), std::move(wavelet));
    } catch (const std::invalid_argument& e) {
      r.fail(std::string("wavelet GFs: ") + e.what());
    }
  }
  try {
    return build_model(std::move(m));
  } catch (const std::invalid_argument& e) {
    r.fail(e.what());
  }
}

}  // namespace deformable_gf
