// Partial model files: the output of a precompute run is written column block by column
// block, so a killed run resumes from what is on disk (checkpoint) and a range of the
// column list can be computed on its own (shard) and joined later (merge_models).
//
// A partial file is a version-3 model file with the root attribute "partial_columns"
// ("first:last" of the column list this run computes), chunked /gf/xi_pp and /gf/xi_up
// datasets of the final shape, and /gf/columns_done (uint8 per column vertex, set
// after the block's rows are flushed). load_model refuses it until finish() has run.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "deformable_gf/io/model_file.h"

namespace deformable_gf {

class ModelCheckpoint {
 public:
  /// Opens `path` for the columns [first, last) of the column list of `skeleton` (mesh,
  /// partition, areas, columns, provenance; no GF blocks needed). An existing partial
  /// file of the same problem (mesh hash, Poisson's ratio, method, discretisation, volume
  /// mesh, held interior, precision, column list and range) is resumed: its done columns are kept. Throws ModelFileError naming what
  /// differs if the file is a partial of another problem or range, or not a model file.
  /// A complete model file at `path` is replaced (recomputed), as save_model would, but
  /// only once its successor is complete: for the whole column list the new model is
  /// computed in "<path>.partial" (resumed from there after a crash) and renamed over
  /// `path` by finish(); the old model stays intact until then.
  /// A new file of the whole column list reserves all it will hold at once - GF blocks,
  /// gravity, the fixed-vertex columns if `fixed_columns`, checksums - so a full disk
  /// fails here ("nothing was computed") and never while the results are written.
  ModelCheckpoint(const std::string& path, const GFModel& skeleton, GFPrecision precision, int first, int last,
                  bool fixed_columns = false);
  ~ModelCheckpoint();
  ModelCheckpoint(const ModelCheckpoint&) = delete;
  ModelCheckpoint& operator=(const ModelCheckpoint&) = delete;

  bool done(int index) const { return done_.at(index) != 0; }
  int num_done() const;  ///< done columns in this file's range

  /// Writes column vertices [first, first + nb) (pp: 3|free| x 3nb, up: 3|fixed| x 3nb),
  /// flushes, then marks them done and flushes again, so a kill never marks unwritten data.
  void write_block(int first, const Eigen::MatrixXd& pp, const Eigen::MatrixXd& up);
  void write_gravity(const Eigen::MatrixXd& gravity_pp, const Eigen::MatrixXd& gravity_up);
  /// Writes the fixed-vertex columns (GFModel::xi_pu, xi_uu) if `m` has them.
  void write_fixed_columns(const GFModel& m);

  /// If this file covers the whole column list and all of it is done: writes the
  /// checksums and drops the partial marker, turning the file into a complete model.
  /// Returns whether it did (a finished shard stays partial until merged).
  bool finish();

 private:
  struct File;
  std::unique_ptr<File> file_;
  std::string target_, path_;  // the output, and the file being written (target or its .partial)
  std::vector<char> done_;
  int first_, last_;
};

/// Before any work: the reason a partial file at `path` (or `path`.partial) cannot be
/// resumed by a run of the problem `skeleton` (mesh hash, Poisson's ratio, method,
/// discretisation, volume mesh and column method where both details name one, held
/// interior, precision and length scale; the column list is checked by ModelCheckpoint once
/// planned), or empty. Reads only metadata, so a tool refuses a stale partial before
/// meshing and factorising instead of after.
std::string partial_problem_mismatch(const std::string& path, const GFModel& skeleton, GFPrecision precision);

/// Joins partial files (shards) of the same problem that together cover every column
/// exactly once into a complete model file at `out`. Throws ModelFileError naming the
/// part and what does not match (mesh hash, material, method, discretisation, volume
/// mesh, column method, precision, column list),
/// a column done in two parts, or the first column no part has done.
void merge_models(const std::vector<std::string>& parts, const std::string& out);

}  // namespace deformable_gf
