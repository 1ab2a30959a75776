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

/// Layout version written by save_model for every model. Version 6 records the kind of
/// GF columns in the root attribute `gf_columns` ("point", "wavelet", "hierarchical")
/// and puts the root attributes (format, version, kind, provenance, length scale,
/// Poisson's ratio, reference shear modulus, precision) and the presence of the optional
/// datasets (levels, hierarchical levels, fixed-vertex columns, gravity, wavelets) under
/// the checksum `root_crc32`; version 7 adds `reciprocal_gf`, the reciprocity the
/// precompute declared (GFModel::reciprocal_gf; older files: method "fem"). load_model reads versions 1 to 7: 1 (no body-force
/// response), 2 (optional /gf/gravity_pp, /gf/gravity_up), 3 (/gf/columns: the free
/// vertices whose GF columns are stored, the rows of /gf/xi_pp and /gf/xi_up), 4 and 5
/// below; those older files have checksums on their datasets only. It refuses any other
/// version and partial files (checkpoints, shards: see model_checkpoint.h).
constexpr int kModelFormatVersion = 7;
/// Version of older wavelet-compressed files (GFModel::wavelet, gf_compress): the GF
/// columns are sparse wavelet blocks in /wavelet instead of /gf/xi_pp and /gf/xi_up.
constexpr int kCompressedModelFormatVersion = 4;
constexpr int kOldestReadableModelFormatVersion = 1;
/// Version of older files whose GF columns are hierarchical (GFModel::column_level,
/// dataset /gf/column_level; thesis 3.5).
constexpr int kHierarchicalModelFormatVersion = 5;
constexpr int kNewestReadableModelFormatVersion = 7;

/// The provenance method of measured models (thesis 6.2, gf_estimate): not reciprocal
/// (the LU path); only these may have /gf/column_origin and /gf/column_uncertainty.
constexpr const char* kMeasuredMethod = "measured";

/// What is at a path, for tools deciding whether they may write there.
enum class ModelFileState {
  Missing,   ///< nothing there
  Other,     ///< a file that is not a GF model (or not readable as one)
  Partial,   ///< a gf_precompute checkpoint or shard
  Complete,  ///< a GF model (not verified: load_model does that)
};
ModelFileState model_file_state(const std::string& path);

/// Writes `model` to `path` atomically (write_atomically, common/atomic_file.h): on any
/// failure `path` is left as it was and no temporary file remains.
void save_model(const GFModel& model, const std::string& path);

/// Reads and fully verifies a model file: format tag, version, dataset shapes,
/// CRC-32 of every array, of the root attributes (version 6), mesh hash, and GFModel::validate(). A wavelet file's wavelet
/// GFs are attached as GFModel::wavelet and decompressed into Xi_pp / Xi_up; its mesh
/// must have subdivision connectivity.
GFModel load_model(const std::string& path);

struct LoadOptions {
  /// Wavelet files: decompress the wavelet GFs into dense Xi_pp / Xi_up (as above). Off,
  /// the model keeps only the compressed GFs (attach_wavelet_gf), which make_solver runs
  /// by fast summation: memory near the compressed size and no decompression at load.
  bool decompress = true;
};
GFModel load_model(const std::string& path, const LoadOptions& options);

}  // namespace deformable_gf
