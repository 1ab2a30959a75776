// The parts of the model file layout that complete files, checkpoints and shards share
// (private to the core; layout in docs/file_format.md).
#pragma once

#include "h5_io.h"

namespace deformable_gf::layout {

constexpr const char* kFormatTag = "deformable_gf GF model";
/// Root attribute present while a file is a checkpoint or shard ("first:last" of the
/// column list it is computing); load_model refuses such files.
constexpr const char* kPartialAttr = "partial_columns";

/// Root attribute of version 6: CRC-32 of root_record() (see write_root_crc).
constexpr const char* kRootCrcAttr = "root_crc32";

/// What the GF columns of a file are. Version 6 names it in the root attribute
/// `gf_columns`; older files tell it by their version (4 wavelet, 5 hierarchical).
enum class ColumnKind { Point, Wavelet, Hierarchical };
ColumnKind column_kind(const h5::Reader& r, hid_t file, int version);

/// The text the root checksum covers: every root attribute that changes the physics or
/// how the file is read (not partial_columns, which a finished file no longer has) and
/// which optional datasets and groups exist. Fails through `r` if an attribute is missing.
std::string root_record(const h5::Reader& r, hid_t file);
/// Writes root_crc32 over the file as it is now: call it when every dataset is in place.
void write_root_crc(h5::Writer& w, hid_t file, const std::string& path);
/// Version 6: fails through `r` unless root_crc32 matches the file.
void check_root_crc(const h5::Reader& r, hid_t file);

/// The column vertex list a model stores (every free vertex when model.columns is empty).
inline const std::vector<int>& stored_columns(const GFModel& m) { return m.columns.empty() ? m.free : m.columns; }

/// GF block `name` with dataset row r = column cols[r] of `m`, in m's precision, with CRC.
void write_gf(h5::Writer& w, const char* name, const GFMatrix& m, const std::vector<Eigen::Index>& cols);

/// Root attributes (without root_crc32), /mesh, /rbvp and /gf/columns of the current
/// format version.
void write_metadata(h5::Writer& w, hid_t file, const GFModel& model, GFPrecision precision);

/// Reads and checks what write_metadata wrote (any readable version; files before
/// version 3 have every free vertex as column). Fills everything but the GF blocks and
/// derive_indices; returns the GF precision.
GFPrecision read_metadata(const h5::Reader& r, hid_t file, GFModel& m, ColumnKind* kind = nullptr);

/// Wavelet GFs of a wavelet model file (group /wavelet; src/io/wavelet_gf_file.cpp).
void write_wavelet_gf(h5::Writer& w, const WaveletGF& gf);
/// Reads and checks /wavelet against the model's partition (m: metadata read and partition indexed).
std::shared_ptr<WaveletGF> read_wavelet_gf(const h5::Reader& r, hid_t file, const GFModel& m);

/// Number of rows of a dataset (fails through `r` if it is missing).
size_t dataset_rows(const h5::Reader& r, hid_t file, const char* name);

}  // namespace deformable_gf::layout
