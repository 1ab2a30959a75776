// The parts of the model file layout that complete files, checkpoints and shards share
// (private to the core; layout in docs/file_format.md).
#pragma once

#include "h5_io.h"

namespace deformable_gf::layout {

constexpr const char* kFormatTag = "deformable_gf GF model";
/// Root attribute present while a file is a checkpoint or shard ("first:last" of the
/// column list it is computing); load_model refuses such files.
constexpr const char* kPartialAttr = "partial_columns";

/// The column vertex list a model stores (every free vertex when model.columns is empty).
inline const std::vector<int>& stored_columns(const GFModel& m) { return m.columns.empty() ? m.free : m.columns; }

/// GF block `name` with dataset row r = column cols[r] of `m`, in m's precision, with CRC.
void write_gf(h5::Writer& w, const char* name, const GFMatrix& m, const std::vector<Eigen::Index>& cols);

/// Root attributes, /mesh, /rbvp and /gf/columns of the current format version.
void write_metadata(h5::Writer& w, hid_t file, const GFModel& model, GFPrecision precision);

/// Reads and checks what write_metadata wrote (any readable version; files before
/// version 3 have every free vertex as column). Fills everything but the GF blocks and
/// index_partition(); returns the GF precision.
GFPrecision read_metadata(const h5::Reader& r, hid_t file, GFModel& m);

/// Wavelet GFs of a version-4 file (group /wavelet; src/multires/wavelet_gf_file.cpp).
void write_wavelet_gf(h5::Writer& w, const WaveletGF& gf);
/// Reads and checks /wavelet against the model's partition (m: metadata read and partition indexed).
std::shared_ptr<WaveletGF> read_wavelet_gf(const h5::Reader& r, hid_t file, const GFModel& m);

/// Number of rows of a dataset (fails through `r` if it is missing).
size_t dataset_rows(const h5::Reader& r, hid_t file, const char* name);

}  // namespace deformable_gf::layout
