// Which GF columns a precompute run computes, and the blocked column loop both backends
// share: contactable subsets (thesis 2.1.6), shards (--columns a:b), resuming from a
// checkpoint (columns already done are skipped), and streaming blocks to a file.
#pragma once

#include <functional>
#include <utility>
#include <vector>

#include "deformable_gf/model/gf_model.h"

namespace deformable_gf {

struct ColumnPlan {
  /// Free vertices to compute GF columns for (any order, no repeats); empty: all free.
  std::vector<int> vertices;
  /// This run computes the column vertices with index in [first, last) of the sorted
  /// column list; last = -1: to the end.
  int first = 0, last = -1;
  /// Alternatively shard `shard` of `shards` (0-based): the range is the shard's equal
  /// share of the column list, resolved when its length is known. shards = 0: unused.
  int shard = 0, shards = 0;
  /// Called once before the first solve with the model as it will be saved, without
  /// its GF blocks (mesh, partition, areas, columns, provenance): opens the checkpoint.
  std::function<void(const GFModel& skeleton)> start;
  /// Index already computed (resuming a checkpoint): skipped. Null: nothing done yet.
  std::function<bool(int index)> done;
  /// Receives every block: column-vertex indices [first, first + nb), the free-vertex
  /// rows (3|free| x 3nb) and support-traction rows (3|fixed| x 3nb). If set, the
  /// model's Xi blocks are left empty (bounded memory); otherwise they are filled.
  std::function<void(int first, const Eigen::MatrixXd& pp, const Eigen::MatrixXd& up)> sink;
};

/// The model's sorted column vertex list (every free vertex if plan.vertices is empty).
/// Throws std::invalid_argument naming a vertex that is not free, a repeat, or a bad range.
std::vector<int> resolve_columns(const ColumnPlan& plan, const GFModel& skeleton);

/// The plan's range [first, last) for a column list of length n (shards resolved).
std::pair<int, int> column_range(const ColumnPlan& plan, int n);

/// Sets model.columns from the plan (left empty when every free vertex gets columns)
/// and re-indexes; throws as resolve_columns.
void apply_columns(GFModel& model, const ColumnPlan& plan);

struct ColumnRunStats {
  int resumed = 0;   ///< column vertices skipped because already done
  int computed = 0;  ///< column vertices solved in this run
};

/// Runs `solve(vertices, pp, up)` over the plan's range in blocks of at most
/// `block_vertices` consecutive not-yet-done column vertices. `model.columns` must be
/// set (resolve_columns; empty = all free). `progress(done, total)` counts scalar
/// columns of the range including resumed ones.
ColumnRunStats run_columns(
    GFModel& model, const ColumnPlan& plan, int block_vertices, GFPrecision precision,
    const std::function<void(int, int)>& progress,
    const std::function<void(const std::vector<int>&, Eigen::MatrixXd&, Eigen::MatrixXd&)>& solve);

}  // namespace deformable_gf
