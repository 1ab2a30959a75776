// Small RAII and checked read/write helpers over the HDF5 C API (private to the core).
#pragma once

#include <hdf5.h>
#include <zlib.h>

#include <algorithm>
#include <string>
#include <vector>

#include "deformable_gf/io/model_file.h"

namespace deformable_gf::h5 {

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
  /// Closes now and returns the status: a close that writes (a file, a dataset) can fail
  /// on a full disk, which the destructor cannot report.
  herr_t reset() {
    const herr_t s = id >= 0 ? close(id) : 0;
    id = -1;
    return s;
  }
};

/// Flushes and closes a file written through Writer, throwing ModelFileError on failure.
inline void close_written_file(H5Handle& file, const std::string& path) {
  const bool flushed = H5Fflush(file, H5F_SCOPE_GLOBAL) >= 0;
  const bool closed = file.reset() >= 0;
  if (!flushed || !closed) throw ModelFileError("cannot write '" + path + "': HDF5 failed to flush or close it (disk full?)");
}

inline uint32_t crc_of(const void* data, size_t bytes) {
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
    check(a.reset(), name);
  }
  template <class T>
  void attr_scalar(hid_t obj, const char* name, hid_t type, T value) {
    H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    H5Handle a(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    check(a.id, name);
    check(H5Awrite(a, type, &value), name);
    check(a.reset(), name);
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
    check(d.reset(), name);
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
  // its CRC-32 (unless `check_crc` is false: read in another precision than stored);
  // `elem_bytes` is the in-memory element size for mem_type.
  void dataset(const char* name, hid_t mem_type, void* out, size_t rows, size_t cols,
               size_t elem_bytes, bool check_crc = true) const {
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
    if (!check_crc) return;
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


}  // namespace deformable_gf::h5
