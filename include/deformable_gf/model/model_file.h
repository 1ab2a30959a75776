// GF model files: versioned, self-describing HDF5 (layout in docs/file_format.md).
#pragma once

#include <stdexcept>
#include <string>

#include "deformable_gf/model/gf_model.h"

namespace deformable_gf {

/// Raised for every problem reading or writing a model file; what() names the file
/// and the problem (not an HDF5 file, truncated, unknown version, checksum mismatch...).
class ModelFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Layout version written by save_model. load_model reads versions 1 (no body-force
/// response), 2 (optional /gf/gravity_pp, /gf/gravity_up) and 3 (/gf/columns: the free
/// vertices whose GF columns are stored, the rows of /gf/xi_pp and /gf/xi_up) and
/// refuses any other, and refuses partial files (checkpoints, shards: see
/// model_checkpoint.h).
constexpr int kModelFormatVersion = 3;
/// Version written for wavelet-compressed models (GFModel::wavelet, gf_compress): the GF
/// columns are sparse wavelet blocks in /wavelet instead of /gf/xi_pp and /gf/xi_up, so
/// readers of version 3 and older refuse such files by their version.
constexpr int kCompressedModelFormatVersion = 4;
constexpr int kOldestReadableModelFormatVersion = 1;
/// Files whose GF columns are hierarchical (GFModel::column_level, dataset
/// /gf/column_level; thesis 3.5) carry this version, so that readers that know only point
/// GFs refuse them instead of reading them as a contactable subset. Point-GF files keep
/// kModelFormatVersion.
constexpr int kHierarchicalModelFormatVersion = 5;
constexpr int kNewestReadableModelFormatVersion = 5;

/// Writes `model` to `path` (atomically: a temporary file renamed into place).
void save_model(const GFModel& model, const std::string& path);

/// Reads and fully verifies a model file: format tag, version, dataset shapes,
/// CRC-32 of every array, mesh hash, and GFModel::validate(). A version-4 file's wavelet
/// GFs are attached as GFModel::wavelet and decompressed into Xi_pp / Xi_up; its mesh
/// must have subdivision connectivity.
GFModel load_model(const std::string& path);

}  // namespace deformable_gf
