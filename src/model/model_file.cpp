#include "deformable_gf/model/model_file.h"

#include <hdf5.h>
#include <zlib.h>

#include <cstdio>
#include <functional>
#include <vector>

namespace deformable_gf {
namespace {

constexpr const char* kFormatTag = "deformable_gf GF model";

// Closes an HDF5 handle on scope exit.
struct H5Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  H5Handle(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  ~H5Handle() {
    if (id >= 0) close(id);
  }
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  operator hid_t() const { return id; }
};

uint32_t crc_of(const void* data, size_t bytes) {
  uLong crc = crc32(0L, Z_NULL, 0);
  const auto* p = static_cast<const Bytef*>(data);
  while (bytes > 0) {  // zlib takes uInt lengths
    const uInt chunk = static_cast<uInt>(std::min<size_t>(bytes, 1u << 30));
    crc = crc32(crc, p, chunk);
    p += chunk;
    bytes -= chunk;
  }
  return static_cast<uint32_t>(crc);
}

class Writer {
 public:
  Writer(hid_t file, const std::string& path) : file_(file), path_(path) {}

  void group(const char* name) {
    H5Handle g(H5Gcreate2(file_, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    check(g.id, name);
  }
  void attr_string(hid_t obj, const char* name, const std::string& value) {
    H5Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type, std::max<size_t>(value.size(), 1));
    H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    H5Handle a(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    check(a.id, name);
    check(H5Awrite(a, type, value.empty() ? "" : value.c_str()), name);
  }
  template <class T>
  void attr_scalar(hid_t obj, const char* name, hid_t type, T value) {
    H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    H5Handle a(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    check(a.id, name);
    check(H5Awrite(a, type, &value), name);
  }
  // 2-D dataset of `rows` x `cols` in C order from a contiguous buffer, plus crc32.
  void dataset(const char* name, hid_t file_type, hid_t mem_type, const void* data, size_t rows,
               size_t cols, size_t elem_bytes) {
    hsize_t dims[2] = {rows, cols};
    H5Handle space(H5Screate_simple(cols ? 2 : 1, dims, nullptr), H5Sclose);
    H5Handle d(H5Dcreate2(file_, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
               H5Dclose);
    check(d.id, name);
    if (rows * std::max<size_t>(cols, 1) > 0)
      check(H5Dwrite(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), name);
    attr_scalar<uint32_t>(d, "crc32", H5T_NATIVE_UINT32,
                          crc_of(data, rows * std::max<size_t>(cols, 1) * elem_bytes));
  }

 private:
  void check(hid_t status, const char* what) {
    if (status < 0)
      throw ModelFileError("cannot write model file '" + path_ + "': HDF5 failed on '" + what +
                           "'");
  }
  hid_t file_;
  std::string path_;
};

class Reader {
 public:
  Reader(hid_t file, const std::string& path) : file_(file), path_(path) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw ModelFileError("model file '" + path_ + "': " + what);
  }
  bool has_attr(hid_t obj, const char* name) const { return H5Aexists(obj, name) > 0; }
  std::string attr_string(hid_t obj, const char* name) const {
    if (!has_attr(obj, name)) fail(std::string("missing attribute '") + name + "'");
    H5Handle a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
    H5Handle type(H5Aget_type(a), H5Tclose);
    if (H5Tget_class(type) != H5T_STRING) fail(std::string("attribute '") + name + "' is not a string");
    const size_t size = H5Tget_size(type);
    std::vector<char> buf(size + 1, '\0');
    H5Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem, size + 1);
    if (H5Aread(a, mem, buf.data()) < 0) fail(std::string("cannot read attribute '") + name + "'");
    return std::string(buf.data());
  }
  template <class T>
  T attr_scalar(hid_t obj, const char* name, hid_t mem_type) const {
    if (!has_attr(obj, name)) fail(std::string("missing attribute '") + name + "'");
    H5Handle a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
    T v{};
    if (H5Aread(a, mem_type, &v) < 0) fail(std::string("cannot read attribute '") + name + "'");
    return v;
  }
  // Reads dataset `name`, checking its shape against {rows, cols} (cols = 0: 1-D) and
  // its CRC-32; `elem_bytes` is the in-memory element size for mem_type.
  void dataset(const char* name, hid_t mem_type, void* out, size_t rows, size_t cols,
               size_t elem_bytes) const {
    if (H5Lexists(file_, name, H5P_DEFAULT) <= 0) fail(std::string("missing dataset '") + name + "'");
    H5Handle d(H5Dopen2(file_, name, H5P_DEFAULT), H5Dclose);
    if (d.id < 0) fail(std::string("cannot open dataset '") + name + "'");
    H5Handle space(H5Dget_space(d), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space);
    hsize_t dims[2] = {0, 0};
    H5Sget_simple_extent_dims(space, dims, nullptr);
    const int want_rank = cols ? 2 : 1;
    if (rank != want_rank || dims[0] != rows || (cols && dims[1] != cols))
      fail(std::string("dataset '") + name + "' has shape " + std::to_string(dims[0]) +
           (rank == 2 ? "x" + std::to_string(dims[1]) : "") + ", expected " +
           std::to_string(rows) + (cols ? "x" + std::to_string(cols) : ""));
    const size_t count = rows * std::max<size_t>(cols, 1);
    if (count > 0 && H5Dread(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
      fail(std::string("cannot read dataset '") + name + "' (file truncated or corrupted)");
    const uint32_t stored = attr_scalar<uint32_t>(d, "crc32", H5T_NATIVE_UINT32);
    if (crc_of(out, count * elem_bytes) != stored)
      fail(std::string("checksum mismatch in dataset '") + name + "': the file is corrupted");
  }
  hid_t dataset_type_class_size(const char* name, size_t& size) const {
    if (H5Lexists(file_, name, H5P_DEFAULT) <= 0) fail(std::string("missing dataset '") + name + "'");
    H5Handle d(H5Dopen2(file_, name, H5P_DEFAULT), H5Dclose);
    H5Handle t(H5Dget_type(d), H5Tclose);
    size = H5Tget_size(t);
    return H5Tget_class(t);
  }

 private:
  hid_t file_;
  std::string path_;
};

std::vector<int32_t> to_i32(const std::vector<int>& v) { return {v.begin(), v.end()}; }

void write_gf(Writer& w, const char* name, const GFMatrix& m) {
  // Dataset row r holds GF column r: Eigen's column-major buffer is written as is.
  std::visit(
      [&](const auto& mat) {
        using Scalar = typename std::decay_t<decltype(mat)>::Scalar;
        const bool is_f = std::is_same_v<Scalar, float>;
        w.dataset(name, is_f ? H5T_IEEE_F32LE : H5T_IEEE_F64LE,
                  is_f ? H5T_NATIVE_FLOAT : H5T_NATIVE_DOUBLE, mat.data(), mat.cols(), mat.rows(),
                  sizeof(Scalar));
      },
      m.data());
}

GFMatrix read_gf(const Reader& r, const char* name, Eigen::Index rows, Eigen::Index cols,
                 GFPrecision precision) {
  if (precision == GFPrecision::Float32) {
    Eigen::MatrixXf m(rows, cols);
    r.dataset(name, H5T_NATIVE_FLOAT, m.data(), cols, rows, sizeof(float));
    return GFMatrix(std::move(m));
  }
  Eigen::MatrixXd m(rows, cols);
  r.dataset(name, H5T_NATIVE_DOUBLE, m.data(), cols, rows, sizeof(double));
  return GFMatrix(std::move(m));
}

struct SilenceHdf5 {
  SilenceHdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};

}  // namespace

void save_model(const GFModel& model, const std::string& path) {
  static SilenceHdf5 silence;
  const std::string problem = model.validate();
  if (!problem.empty()) throw ModelFileError("refusing to write invalid model to '" + path + "': " + problem);
  const std::string tmp = path + ".tmp";
  {
    H5Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (file.id < 0) throw ModelFileError("cannot create model file '" + tmp + "'");
    Writer w(file, path);
    w.attr_string(file, "format", kFormatTag);
    w.attr_scalar<int32_t>(file, "format_version", H5T_STD_I32LE, kModelFormatVersion);
    w.attr_string(file, "method", model.provenance.method);
    w.attr_string(file, "mesh_hash", model.provenance.mesh_hash);
    w.attr_string(file, "tool_version", model.provenance.tool_version);
    w.attr_string(file, "created_utc", model.provenance.created_utc);
    w.attr_string(file, "source", model.provenance.source);
    w.attr_string(file, "details", model.provenance.details);
    w.attr_scalar<double>(file, "length_scale_m", H5T_IEEE_F64LE, model.length_scale_m);
    w.attr_scalar<double>(file, "poisson_ratio", H5T_IEEE_F64LE, model.poisson_ratio);
    w.attr_scalar<double>(file, "reference_shear_modulus", H5T_IEEE_F64LE, 1.0);
    w.attr_string(file, "gf_precision",
                  model.xi_pp.precision() == GFPrecision::Float32 ? "float32" : "float64");
    w.group("/mesh");
    w.group("/rbvp");
    w.group("/gf");
    w.dataset("/mesh/vertices", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, model.mesh.vertices.data(),
              model.mesh.vertices.cols(), 3, sizeof(double));
    const Eigen::Matrix<int32_t, 3, Eigen::Dynamic> faces = model.mesh.faces.cast<int32_t>();
    w.dataset("/mesh/faces", H5T_STD_I32LE, H5T_NATIVE_INT32, faces.data(), faces.cols(), 3,
              sizeof(int32_t));
    const auto fixed = to_i32(model.fixed), free = to_i32(model.free);
    w.dataset("/rbvp/fixed", H5T_STD_I32LE, H5T_NATIVE_INT32, fixed.data(), fixed.size(), 0,
              sizeof(int32_t));
    w.dataset("/rbvp/free", H5T_STD_I32LE, H5T_NATIVE_INT32, free.data(), free.size(), 0,
              sizeof(int32_t));
    w.dataset("/rbvp/areas", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, model.areas.data(),
              model.areas.size(), 0, sizeof(double));
    write_gf(w, "/gf/xi_pp", model.xi_pp);
    write_gf(w, "/gf/xi_up", model.xi_up);
    if (model.has_gravity()) {  // row k: response to the unit body force along axis k
      w.dataset("/gf/gravity_pp", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, model.gravity_pp.data(), 3,
                model.gravity_pp.rows(), sizeof(double));
      w.dataset("/gf/gravity_up", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, model.gravity_up.data(), 3,
                model.gravity_up.rows(), sizeof(double));
    }
    if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) throw ModelFileError("cannot flush '" + tmp + "'");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw ModelFileError("cannot rename '" + tmp + "' to '" + path + "'");
}

GFModel load_model(const std::string& path) {
  static SilenceHdf5 silence;
  if (FILE* f = std::fopen(path.c_str(), "rb")) std::fclose(f);
  else throw ModelFileError("model file '" + path + "' does not exist or cannot be read");
  if (H5Fis_hdf5(path.c_str()) <= 0)
    throw ModelFileError("model file '" + path + "' is not an HDF5 file (or is truncated)");
  H5Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (file.id < 0)
    throw ModelFileError("model file '" + path + "' cannot be opened by HDF5 (truncated or corrupted)");
  Reader r(file, path);
  if (!r.has_attr(file, "format") || r.attr_string(file, "format") != kFormatTag)
    r.fail("not a deformable_gf GF model (no 'format' tag \"" + std::string(kFormatTag) + "\")");
  const int version = r.attr_scalar<int32_t>(file, "format_version", H5T_NATIVE_INT32);
  if (version < kOldestReadableModelFormatVersion || version > kModelFormatVersion)
    r.fail("format version " + std::to_string(version) + " is not supported; this build (" +
           tool_version() + ") reads versions " + std::to_string(kOldestReadableModelFormatVersion) + " to " +
           std::to_string(kModelFormatVersion) + "; recompute the model with this build's gf_precompute");

  GFModel m;
  m.provenance.format_version = version;
  m.provenance.method = r.attr_string(file, "method");
  m.provenance.mesh_hash = r.attr_string(file, "mesh_hash");
  m.provenance.tool_version = r.attr_string(file, "tool_version");
  m.provenance.created_utc = r.attr_string(file, "created_utc");
  m.provenance.source = r.attr_string(file, "source");
  m.provenance.details = r.attr_string(file, "details");
  m.length_scale_m = r.attr_scalar<double>(file, "length_scale_m", H5T_NATIVE_DOUBLE);
  m.poisson_ratio = r.attr_scalar<double>(file, "poisson_ratio", H5T_NATIVE_DOUBLE);
  const std::string prec = r.attr_string(file, "gf_precision");
  if (prec != "float32" && prec != "float64") r.fail("unknown gf_precision '" + prec + "'");
  const GFPrecision precision = prec == "float32" ? GFPrecision::Float32 : GFPrecision::Float64;

  auto rows_of = [&](const char* name) -> size_t {
    if (H5Lexists(file, name, H5P_DEFAULT) <= 0) r.fail(std::string("missing dataset '") + name + "'");
    H5Handle d(H5Dopen2(file, name, H5P_DEFAULT), H5Dclose);
    H5Handle s(H5Dget_space(d), H5Sclose);
    hsize_t dims[2] = {0, 0};
    H5Sget_simple_extent_dims(s, dims, nullptr);
    return dims[0];
  };
  if (H5Lexists(file, "/mesh", H5P_DEFAULT) <= 0 || H5Lexists(file, "/rbvp", H5P_DEFAULT) <= 0 ||
      H5Lexists(file, "/gf", H5P_DEFAULT) <= 0)
    r.fail("missing group /mesh, /rbvp or /gf");
  const size_t n = rows_of("/mesh/vertices"), nf = rows_of("/mesh/faces");
  const size_t nu = rows_of("/rbvp/fixed"), np = rows_of("/rbvp/free");
  m.mesh.vertices.resize(3, n);
  r.dataset("/mesh/vertices", H5T_NATIVE_DOUBLE, m.mesh.vertices.data(), n, 3, sizeof(double));
  Eigen::Matrix<int32_t, 3, Eigen::Dynamic> faces(3, nf);
  r.dataset("/mesh/faces", H5T_NATIVE_INT32, faces.data(), nf, 3, sizeof(int32_t));
  m.mesh.faces = faces.cast<int>();
  std::vector<int32_t> fixed(nu), free(np);
  r.dataset("/rbvp/fixed", H5T_NATIVE_INT32, fixed.data(), nu, 0, sizeof(int32_t));
  r.dataset("/rbvp/free", H5T_NATIVE_INT32, free.data(), np, 0, sizeof(int32_t));
  m.fixed.assign(fixed.begin(), fixed.end());
  m.free.assign(free.begin(), free.end());
  m.areas.resize(n);
  r.dataset("/rbvp/areas", H5T_NATIVE_DOUBLE, m.areas.data(), n, 0, sizeof(double));
  for (const char* gf : {"/gf/xi_pp", "/gf/xi_up"}) {
    size_t size = 0;
    if (r.dataset_type_class_size(gf, size) != H5T_FLOAT ||
        size != (precision == GFPrecision::Float32 ? 4u : 8u))
      r.fail(std::string("dataset '") + gf + "' does not hold " + prec + " values");
  }
  m.xi_pp = read_gf(r, "/gf/xi_pp", 3 * np, 3 * np, precision);
  m.xi_up = read_gf(r, "/gf/xi_up", 3 * nu, 3 * np, precision);
  const bool pp = H5Lexists(file, "/gf/gravity_pp", H5P_DEFAULT) > 0, up = H5Lexists(file, "/gf/gravity_up", H5P_DEFAULT) > 0;
  if (pp != up) r.fail("only one of /gf/gravity_pp and /gf/gravity_up is present");
  if (pp && version < 2) r.fail("version 1 files have no gravity datasets, but this one does");
  if (pp) {
    m.gravity_pp.resize(3 * np, 3);
    m.gravity_up.resize(3 * nu, 3);
    r.dataset("/gf/gravity_pp", H5T_NATIVE_DOUBLE, m.gravity_pp.data(), 3, 3 * np, sizeof(double));
    r.dataset("/gf/gravity_up", H5T_NATIVE_DOUBLE, m.gravity_up.data(), 3, 3 * nu, sizeof(double));
  }
  m.index_partition();
  const std::string problem = m.validate();
  if (!problem.empty()) r.fail(problem);
  const std::string problem_mesh = check_closed_manifold(m.mesh);
  if (!problem_mesh.empty()) r.fail("stored mesh is invalid: " + problem_mesh);
  if (mesh_hash(m.mesh, m.fixed) != m.provenance.mesh_hash)
    r.fail("mesh hash does not match the stored mesh and support: the file is corrupted");
  return m;
}

}  // namespace deformable_gf
