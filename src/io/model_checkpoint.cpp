#include "deformable_gf/io/model_checkpoint.h"

#include <filesystem>
#include <cstdio>
#include <type_traits>
#include <variant>
#include <sys/stat.h>

#include "model_layout.h"

namespace deformable_gf {
namespace {

using namespace h5;

constexpr int kChunkRows = 24;  // 8 column vertices per HDF5 chunk

bool exists(const std::string& path) {
  struct stat st{};
  return stat(path.c_str(), &st) == 0;
}

hid_t file_type(GFPrecision p) { return p == GFPrecision::Float32 ? H5T_IEEE_F32LE : H5T_IEEE_F64LE; }

void create_chunked(hid_t file, const char* name, hid_t type, hsize_t rows, hsize_t cols, bool reserve) {
  hsize_t dims[2] = {rows, cols}, chunk[2] = {std::min<hsize_t>(rows, kChunkRows), std::max<hsize_t>(cols, 1)};
  H5Handle space(H5Screate_simple(cols ? 2 : 1, dims, nullptr), H5Sclose);
  H5Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_chunk(dcpl, cols ? 2 : 1, chunk);
  // Reserve the whole dataset now (written with fill values): a full disk then fails
  // here, before any column is solved, and the column blocks later only overwrite
  // reserved space - the file does not grow while columns are checkpointed.
  // (Shards do not reserve: they would each take the whole column list's space.)
  if (reserve) {
    H5Pset_alloc_time(dcpl, H5D_ALLOC_TIME_EARLY);
    H5Pset_fill_time(dcpl, H5D_FILL_TIME_ALLOC);
  }
  H5Handle d(H5Dcreate2(file, name, type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
  if (d.id < 0) throw ModelFileError(std::string("cannot create dataset '") + name + "'");
}

// Writes rows [r0, r0 + nrows) of a 2-D (or 1-D if cols == 0) dataset from C-order `data`.
void write_rows(hid_t file, const char* name, hid_t mem_type, const void* data, hsize_t r0, hsize_t nrows,
                hsize_t cols, const std::string& path) {
  H5Handle d(H5Dopen2(file, name, H5P_DEFAULT), H5Dclose);
  H5Handle fs(H5Dget_space(d), H5Sclose);
  hsize_t start[2] = {r0, 0}, count[2] = {nrows, cols};
  H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, nullptr, count, nullptr);
  H5Handle ms(H5Screate_simple(cols ? 2 : 1, count, nullptr), H5Sclose);
  if (d.id < 0 || H5Dwrite(d, mem_type, ms, fs, H5P_DEFAULT, data) < 0)
    throw ModelFileError("cannot write '" + std::string(name) + "' to '" + path + "' (disk full?)");
}

void reserve_crc(hid_t dataset, const char* name);

// Reserves a whole contiguous dataset and its crc32 attribute (0 until filled): the data
// written after the column solves (gravity, fixed-vertex columns, checksums) then only
// overwrites space the file already has, so a full disk cannot strike there.
void reserve(hid_t file, const char* name, hid_t type, hsize_t rows, hsize_t cols) {
  hsize_t dims[2] = {rows, cols};
  H5Handle space(H5Screate_simple(2, dims, nullptr), H5Sclose);
  H5Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_alloc_time(dcpl, H5D_ALLOC_TIME_EARLY);
  H5Pset_fill_time(dcpl, H5D_FILL_TIME_ALLOC);
  H5Handle d(H5Dcreate2(file, name, type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
  if (d.id < 0) throw ModelFileError(std::string("cannot create dataset '") + name + "'");
  reserve_crc(d, name);
}

void reserve_crc(hid_t dataset, const char* name) {
  const uint32_t zero = 0;
  H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  H5Handle a(H5Acreate2(dataset, "crc32", H5T_NATIVE_UINT32, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (a.id < 0 || H5Awrite(a, H5T_NATIVE_UINT32, &zero) < 0)
    throw ModelFileError(std::string("cannot reserve the checksum of '") + name + "'");
}

void set_crc(hid_t dataset, uint32_t crc, const char* name, const std::string& path) {
  H5Handle a(H5Aopen(dataset, "crc32", H5P_DEFAULT), H5Aclose);
  if (a.id < 0 || H5Awrite(a, H5T_NATIVE_UINT32, &crc) < 0)
    throw ModelFileError("cannot write the checksum of '" + std::string(name) + "' to '" + path + "' (disk full?)");
}

// Writes a whole dataset (C-order `data`) that either was reserved - overwritten in
// place - or, in shards, is created now; then its crc32.
void write_whole(hid_t file, const char* name, hid_t file_type, hid_t mem_type, const void* data, hsize_t rows,
                 hsize_t cols, size_t elem_bytes, const std::string& path) {
  if (H5Lexists(file, name, H5P_DEFAULT) <= 0) {
    Writer w(file, path);
    w.dataset(name, file_type, mem_type, data, rows, cols, elem_bytes);
    return;
  }
  H5Handle d(H5Dopen2(file, name, H5P_DEFAULT), H5Dclose);
  if (d.id < 0 || H5Dwrite(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    throw ModelFileError("cannot write '" + std::string(name) + "' to '" + path + "' (disk full?)");
  set_crc(d, crc_of(data, rows * cols * elem_bytes), name, path);
}

template <class Scalar>
void read_rows(hid_t file, const char* name, hid_t mem_type, Scalar* out, hsize_t r0, hsize_t nrows, hsize_t cols) {
  H5Handle d(H5Dopen2(file, name, H5P_DEFAULT), H5Dclose);
  H5Handle fs(H5Dget_space(d), H5Sclose);
  hsize_t start[2] = {r0, 0}, count[2] = {nrows, cols};
  H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, nullptr, count, nullptr);
  H5Handle ms(H5Screate_simple(2, count, nullptr), H5Sclose);
  if (H5Dread(d, mem_type, ms, fs, H5P_DEFAULT, out) < 0)
    throw ModelFileError(std::string("cannot read '") + name + "'");
}

// CRC-32 of a whole GF dataset as load_model computes it, read a few chunks at a time.
template <class Scalar>
uint32_t dataset_crc(hid_t file, const char* name, hid_t mem_type, hsize_t rows, hsize_t cols) {
  uLong crc = crc32(0L, Z_NULL, 0);
  std::vector<Scalar> buf;
  for (hsize_t r0 = 0; r0 < rows; r0 += 8 * kChunkRows) {
    const hsize_t nr = std::min<hsize_t>(8 * kChunkRows, rows - r0);
    buf.resize(nr * cols);
    if (cols) read_rows(file, name, mem_type, buf.data(), r0, nr, cols);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(buf.data()), static_cast<uInt>(buf.size() * sizeof(Scalar)));
  }
  return static_cast<uint32_t>(crc);
}

std::string range_string(int first, int last) { return std::to_string(first) + ":" + std::to_string(last); }

// What a partial file says about its problem, to compare with the run or other parts.
struct PartInfo {
  GFModel meta;
  GFPrecision precision;
  std::string range;
  std::vector<char> done;
};

PartInfo read_part(const Reader& r, hid_t file) {
  PartInfo p;
  if (!r.has_attr(file, layout::kPartialAttr))
    r.fail("is a complete model, not a partial (checkpoint or shard) file");
  p.precision = layout::read_metadata(r, file, p.meta);
  p.range = r.attr_string(file, layout::kPartialAttr);
  derive_indices(p.meta);
  const size_t nc = layout::stored_columns(p.meta).size();
  p.done.resize(nc);
  // no checksum: the mask changes with every block
  if (layout::dataset_rows(r, file, "/gf/columns_done") != nc) r.fail("/gf/columns_done has the wrong length");
  H5Handle d(H5Dopen2(file, "/gf/columns_done", H5P_DEFAULT), H5Dclose);
  if (nc && H5Dread(d, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.done.data()) < 0)
    r.fail("cannot read /gf/columns_done");
  return p;
}

// The discretisation the provenance details name before their ':' (e.g. "linear
// tetrahedra" or "quadratic tetrahedra (10-node)"), or empty.
std::string discretisation(const GFModel& m) {
  const size_t colon = m.provenance.details.find(':');
  return colon == std::string::npos ? std::string() : m.provenance.details.substr(0, colon);
}

// The volume mesh the details describe after the discretisation, up to the first ';'
// (node and element counts, TetGen options), or empty: a different --max-volume or
// --quality makes a different mesh, whose columns must not be mixed with these.
std::string volume_mesh(const GFModel& m) {
  const std::string& d = m.provenance.details;
  const size_t colon = d.find(':');
  if (colon == std::string::npos) return {};
  const size_t from = d.find_first_not_of(' ', colon + 1), semi = d.find(';', colon);
  if (from == std::string::npos || from >= semi) return {};
  return d.substr(from, semi == std::string::npos ? std::string::npos : semi - from);
}

// The clause of the details that follows the ';' at `semi` (leading spaces skipped, up to
// the next ';'), or empty when there is no such ';' (semi = npos).
std::string clause_after(const std::string& d, size_t semi) {
  if (semi == std::string::npos) return {};
  const size_t from = d.find_first_not_of(' ', semi + 1);
  if (from == std::string::npos) return {};
  const size_t end = d.find(';', from);
  return d.substr(from, end == std::string::npos ? std::string::npos : end - from);
}

// The factorisation / column method the details name after their first ';' (e.g. "CHOLMOD
// supernodal LLT" for FEM column solves), or empty: columns of different methods agree
// only to rounding, and a file says which one made all of its columns.
std::string column_method(const GFModel& m) { return clause_after(m.provenance.details, m.provenance.details.find(';')); }

// The clause of the details that names a held volume whose interior nodes are held too
// ("interior nodes held in ...", precompute/fem_precompute.h), or empty: those columns
// solve another problem than the ones made without it, or with another volume.
std::string held_interior(const GFModel& m) {
  return clause_after(m.provenance.details, m.provenance.details.find("; interior nodes held in "));
}

// Empty if `b` belongs to the same problem as `a` as far as known before the columns are
// planned (mesh and support, material, method, discretisation, volume mesh and column
// method where both name one, precision, length scale), otherwise what differs.
std::string problem_mismatch(const GFModel& a, GFPrecision pa, const GFModel& b, GFPrecision pb) {
  if (a.provenance.mesh_hash != b.provenance.mesh_hash) return "mesh hash (a different mesh or fixed region)";
  if (a.poisson_ratio != b.poisson_ratio)
    return "material (Poisson's ratio " + std::to_string(b.poisson_ratio) + " vs " + std::to_string(a.poisson_ratio) + ")";
  if (a.provenance.method != b.provenance.method)
    return "method (" + b.provenance.method + " vs " + a.provenance.method + ")";
  const std::string da = discretisation(a), db = discretisation(b);
  if (!da.empty() && !db.empty() && da != db) return "discretisation (" + db + " vs " + da + ")";
  const std::string va = volume_mesh(a), vb = volume_mesh(b);
  if (!va.empty() && !vb.empty() && va != vb) return "volume mesh (" + vb + " vs " + va + ")";
  const std::string ha = held_interior(a), hb = held_interior(b);
  if (ha != hb)
    return "held interior (" + (hb.empty() ? std::string("surface holds only") : hb) + " vs " +
           (ha.empty() ? std::string("surface holds only") : ha) + ")";
  const std::string ca = column_method(a), cb = column_method(b);
  if (!ca.empty() && !cb.empty() && ca != cb) return "column method (" + cb + " vs " + ca + ")";
  if (pa != pb) return "GF precision";
  if (a.length_scale_m != b.length_scale_m) return "length scale";
  return {};
}

// The same, and the column list.
std::string mismatch(const GFModel& a, GFPrecision pa, const GFModel& b, GFPrecision pb) {
  const std::string d = problem_mismatch(a, pa, b, pb);
  if (!d.empty()) return d;
  if (layout::stored_columns(a) != layout::stored_columns(b)) return "GF column list (contactable region)";
  return {};
}

// The done mask is kept fresh in the file; its crc32 attribute is written at finish only.
void write_done(hid_t file, const std::vector<char>& done, int first, int nb, const std::string& path) {
  write_rows(file, "/gf/columns_done", H5T_NATIVE_UINT8, done.data() + first, first, nb, 0, path);
}

}  // namespace

struct ModelCheckpoint::File {
  H5Handle h;
  GFPrecision precision;
  size_t np3, nu3, nc;
  explicit File(hid_t id) : h(id, H5Fclose) {}
};

ModelCheckpoint::ModelCheckpoint(const std::string& path, const GFModel& skeleton, GFPrecision precision,
                                 int first, int last, bool fixed_columns)
    : target_(path), path_(path), first_(first), last_(last) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const size_t nc = layout::stored_columns(skeleton).size();
  const std::string range = range_string(first, last);
  const bool whole_range = first == 0 && last == static_cast<int>(nc);
  // Opens `file` to resume it; false if it is a finished model.
  auto open_partial = [&](const std::string& file) {
    if (H5Fis_hdf5(file.c_str()) <= 0)
      throw ModelFileError("'" + file + "' exists and is not a model file; remove it or choose another --output");
    file_ = std::make_unique<File>(H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
    if (file_->h.id < 0) throw ModelFileError("cannot open '" + file + "' to resume it");
    if (H5Aexists(file_->h, layout::kPartialAttr) > 0) return true;
    file_.reset();
    return false;
  };
  if (exists(path) && !open_partial(path)) {
    // A finished model is replaced only when its successor is complete: the new one is
    // computed (and resumed after a crash) in "<path>.partial" and renamed over it at the end.
    if (!whole_range) {
      if (std::remove(path.c_str()) != 0) throw ModelFileError("cannot replace '" + path + "'");
    } else {
      path_ = path + ".partial";
      if (exists(path_) && !open_partial(path_))
        throw ModelFileError("'" + path_ + "' is a finished model, not a partial one; remove it");
    }
  }
  if (file_) {
    Reader r(file_->h, path_);
    PartInfo p = read_part(r, file_->h);
    const std::string diff = mismatch(skeleton, precision, p.meta, p.precision);
    if (!diff.empty())
      throw ModelFileError("cannot resume '" + path_ + "': it is a partial model of another problem (different " +
                           diff + "); remove it or choose another --output");
    if (p.range != range)
      throw ModelFileError("cannot resume '" + path_ + "': it computes columns " + p.range + ", this run " + range);
    done_ = std::move(p.done);
  } else {
    file_ = std::make_unique<File>(H5Fcreate(path_.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, H5P_DEFAULT));
    if (file_->h.id < 0) throw ModelFileError("cannot create model file '" + path_ + "'");
    try {
      Writer w(file_->h, path_);
      layout::write_metadata(w, file_->h, skeleton, precision);
      w.attr_string(file_->h, layout::kPartialAttr, range);
      const bool whole = first == 0 && last == static_cast<int>(nc);
      create_chunked(file_->h, "/gf/xi_pp", file_type(precision), 3 * nc, 3 * skeleton.free.size(), whole);
      create_chunked(file_->h, "/gf/xi_up", file_type(precision), 3 * nc, 3 * skeleton.fixed.size(), whole);
      create_chunked(file_->h, "/gf/columns_done", H5T_STD_U8LE, nc, 0, true);
      if (whole) {  // everything the end of the run writes, so that it cannot meet a full disk
        const hsize_t np3 = 3 * skeleton.free.size(), nu3 = 3 * skeleton.fixed.size();
        for (const char* name : {"/gf/xi_pp", "/gf/xi_up"}) {
          H5Handle d(H5Dopen2(file_->h, name, H5P_DEFAULT), H5Dclose);
          reserve_crc(d, name);
        }
        reserve(file_->h, "/gf/gravity_pp", H5T_IEEE_F64LE, 3, np3);
        reserve(file_->h, "/gf/gravity_up", H5T_IEEE_F64LE, 3, nu3);
        if (fixed_columns) {
          reserve(file_->h, "/gf/xi_pu", file_type(precision), nu3, np3);
          reserve(file_->h, "/gf/xi_uu", file_type(precision), nu3, nu3);
        }
      }
      if (H5Fflush(file_->h, H5F_SCOPE_GLOBAL) < 0) throw ModelFileError("flush failed");
    } catch (const ModelFileError& e) {
      // nothing computed yet: leave no broken file behind
      file_.reset();
      std::remove(path_.c_str());
      throw ModelFileError("cannot reserve the model file '" + path_ + "' (" + e.what() +
                           "; disk full?): nothing was computed");
    }
    done_.assign(nc, 0);
  }
  file_->precision = precision;
  file_->np3 = 3 * skeleton.free.size();
  file_->nu3 = 3 * skeleton.fixed.size();
  file_->nc = nc;
}

ModelCheckpoint::~ModelCheckpoint() = default;

int ModelCheckpoint::num_done() const {
  int k = 0;
  for (int i = first_; i < last_; ++i) k += done_[i] != 0;
  return k;
}

void ModelCheckpoint::write_block(int first, const Eigen::MatrixXd& pp, const Eigen::MatrixXd& up) {
  const hsize_t nb = pp.cols() / 3;
  // column-major (rows x 3nb) = C-order (3nb x rows): dataset rows are GF columns
  write_rows(file_->h, "/gf/xi_pp", H5T_NATIVE_DOUBLE, pp.data(), 3 * first, 3 * nb, file_->np3, path_);
  write_rows(file_->h, "/gf/xi_up", H5T_NATIVE_DOUBLE, up.data(), 3 * first, 3 * nb, file_->nu3, path_);
  if (H5Fflush(file_->h, H5F_SCOPE_GLOBAL) < 0) throw ModelFileError("cannot flush '" + path_ + "' (disk full?)");
  for (hsize_t b = 0; b < nb; ++b) done_[first + b] = 1;
  write_done(file_->h, done_, first, static_cast<int>(nb), path_);
  if (H5Fflush(file_->h, H5F_SCOPE_GLOBAL) < 0) throw ModelFileError("cannot flush '" + path_ + "' (disk full?)");
}

void ModelCheckpoint::write_gravity(const Eigen::MatrixXd& gpp, const Eigen::MatrixXd& gup) {
  if (gpp.cols() != 3) return;
  write_whole(file_->h, "/gf/gravity_pp", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, gpp.data(), 3, gpp.rows(),
              sizeof(double), path_);
  write_whole(file_->h, "/gf/gravity_up", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, gup.data(), 3, gup.rows(),
              sizeof(double), path_);
  if (H5Fflush(file_->h, H5F_SCOPE_GLOBAL) < 0) throw ModelFileError("cannot flush '" + path_ + "' (disk full?)");
}

void ModelCheckpoint::write_fixed_columns(const GFModel& m) {
  if (!m.has_fixed_columns()) return;
  // Dataset row r holds column r, as write_gf lays GF blocks out.
  for (auto [name, g] : {std::pair<const char*, const GFMatrix*>{"/gf/xi_pu", &m.xi_pu}, {"/gf/xi_uu", &m.xi_uu}})
    std::visit(
        [&, name = name](const auto& mat) {
          using Scalar = typename std::decay_t<decltype(mat)>::Scalar;
          const bool is_f = std::is_same_v<Scalar, float>;
          write_whole(file_->h, name, is_f ? H5T_IEEE_F32LE : H5T_IEEE_F64LE, is_f ? H5T_NATIVE_FLOAT : H5T_NATIVE_DOUBLE,
                      mat.data(), mat.cols(), mat.rows(), sizeof(Scalar), path_);
        },
        g->data());
  if (H5Fflush(file_->h, H5F_SCOPE_GLOBAL) < 0) throw ModelFileError("cannot flush '" + path_ + "' (disk full?)");
}

bool ModelCheckpoint::finish() {
  if (first_ != 0 || last_ != static_cast<int>(file_->nc) || num_done() != last_) return false;
  Writer w(file_->h, path_);
  const hsize_t rows = 3 * file_->nc;
  for (auto [name, cols] : {std::pair<const char*, size_t>{"/gf/xi_pp", file_->np3}, {"/gf/xi_up", file_->nu3}}) {
    const uint32_t crc = file_->precision == GFPrecision::Float32
                             ? dataset_crc<float>(file_->h, name, H5T_NATIVE_FLOAT, rows, cols)
                             : dataset_crc<double>(file_->h, name, H5T_NATIVE_DOUBLE, rows, cols);
    H5Handle d(H5Dopen2(file_->h, name, H5P_DEFAULT), H5Dclose);
    if (H5Aexists(d, "crc32") > 0)
      set_crc(d, crc, name, path_);  // reserved when the file was created
    else
      w.attr_scalar<uint32_t>(d, "crc32", H5T_NATIVE_UINT32, crc);
  }
  H5Ldelete(file_->h, "/gf/columns_done", H5P_DEFAULT);
  // with every dataset in place; a checkpoint begun by an older build keeps its version
  if (Reader(file_->h, path_).attr_scalar<int32_t>(file_->h, "format_version", H5T_NATIVE_INT32) >= 6)
    layout::write_root_crc(w, file_->h, path_);
  H5Adelete(file_->h, layout::kPartialAttr);  // last: until here a rerun finishes again
  close_written_file(file_->h, path_);
  if (path_ != target_) {  // the finished successor replaces the old model in one step
    std::error_code ec;
    std::filesystem::rename(path_, target_, ec);
    if (ec) throw ModelFileError("cannot replace '" + target_ + "' with '" + path_ + "': " + ec.message());
  }
  return true;
}

void merge_models(const std::vector<std::string>& parts, const std::string& out) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (parts.empty()) throw ModelFileError("gf_merge: no parts given");
  GFModel merged;
  GFPrecision precision = GFPrecision::Float32;
  std::vector<int> owner;  // column index -> part that has it
  Eigen::MatrixXd pp, up;  // full-width GF blocks, filled part by part
  for (size_t k = 0; k < parts.size(); ++k) {
    if (!exists(parts[k]) || H5Fis_hdf5(parts[k].c_str()) <= 0)
      throw ModelFileError("part '" + parts[k] + "' does not exist or is not an HDF5 file");
    H5Handle file(H5Fopen(parts[k].c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    Reader r(file, parts[k]);
    PartInfo p = read_part(r, file);
    if (k == 0) {
      merged = p.meta;
      precision = p.precision;
      owner.assign(p.done.size(), -1);
      pp = Eigen::MatrixXd::Zero(3 * merged.free.size(), 3 * merged.free.size());
      up = Eigen::MatrixXd::Zero(3 * merged.fixed.size(), 3 * merged.free.size());
    } else {
      const std::string diff = mismatch(merged, precision, p.meta, p.precision);
      if (!diff.empty())
        throw ModelFileError("part '" + parts[k] + "' does not belong with '" + parts[0] + "': different " + diff);
    }
    const auto& cols = layout::stored_columns(merged);
    Eigen::MatrixXd rows_pp(pp.rows(), 3), rows_up(up.rows(), 3);
    for (size_t c = 0; c < p.done.size(); ++c) {
      if (!p.done[c]) continue;
      if (owner[c] >= 0)
        throw ModelFileError("column vertex " + std::to_string(cols[c]) + " (index " + std::to_string(c) +
                             ") is in both '" + parts[owner[c]] + "' and '" + parts[k] + "': shards overlap");
      owner[c] = static_cast<int>(k);
      read_rows(file, "/gf/xi_pp", H5T_NATIVE_DOUBLE, rows_pp.data(), 3 * c, 3, pp.rows());
      read_rows(file, "/gf/xi_up", H5T_NATIVE_DOUBLE, rows_up.data(), 3 * c, 3, up.rows());
      pp.middleCols<3>(3 * merged.free_index()[cols[c]]) = rows_pp;
      up.middleCols<3>(3 * merged.free_index()[cols[c]]) = rows_up;
    }
    if (!merged.has_fixed_columns() && H5Lexists(file, "/gf/xi_pu", H5P_DEFAULT) > 0) {
      const size_t np3 = pp.rows(), nu3 = up.rows();
      Eigen::MatrixXd pu(np3, nu3), uu(nu3, nu3);
      r.dataset("/gf/xi_pu", H5T_NATIVE_DOUBLE, pu.data(), nu3, np3, sizeof(double), false);
      r.dataset("/gf/xi_uu", H5T_NATIVE_DOUBLE, uu.data(), nu3, nu3, sizeof(double), false);
      merged.xi_pu = GFMatrix(pu, precision);
      merged.xi_uu = GFMatrix(uu, precision);
    }
    if (!merged.has_gravity() && H5Lexists(file, "/gf/gravity_pp", H5P_DEFAULT) > 0) {
      merged.gravity_pp.resize(pp.rows(), 3);
      merged.gravity_up.resize(up.rows(), 3);
      r.dataset("/gf/gravity_pp", H5T_NATIVE_DOUBLE, merged.gravity_pp.data(), 3, pp.rows(), sizeof(double));
      r.dataset("/gf/gravity_up", H5T_NATIVE_DOUBLE, merged.gravity_up.data(), 3, up.rows(), sizeof(double));
    }
  }
  for (size_t c = 0; c < owner.size(); ++c)
    if (owner[c] < 0)
      throw ModelFileError("no part has column vertex " + std::to_string(layout::stored_columns(merged)[c]) +
                           " (index " + std::to_string(c) + " of " + std::to_string(owner.size()) +
                           "): shards do not cover the column list");
  merged.xi_pp = GFMatrix(pp, precision);
  merged.xi_up = GFMatrix(up, precision);
  save_model(merged, out);
}

std::string partial_problem_mismatch(const std::string& path, const GFModel& skeleton, GFPrecision precision) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  for (const std::string& f : {path, path + ".partial"}) {
    if (!exists(f) || H5Fis_hdf5(f.c_str()) <= 0) continue;  // ModelCheckpoint reports these itself
    H5Handle h(H5Fopen(f.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (h.id < 0 || H5Aexists(h, layout::kPartialAttr) <= 0) continue;
    Reader r(h, f);
    PartInfo p = read_part(r, h);
    const std::string diff = problem_mismatch(skeleton, precision, p.meta, p.precision);
    if (!diff.empty())
      return "'" + f + "' is a partial model of another problem (different " + diff +
             "); remove it or choose another --output";
  }
  return {};
}

}  // namespace deformable_gf
