#include "deformable_gf/precompute/column_plan.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace deformable_gf {

std::vector<int> resolve_columns(const ColumnPlan& plan, const GFModel& m) {
  std::vector<int> cols = plan.vertices.empty() ? m.free : plan.vertices;
  std::sort(cols.begin(), cols.end());
  for (size_t i = 0; i < cols.size(); ++i) {
    if (!m.is_free(cols[i]))
      throw std::invalid_argument("contactable vertex " + std::to_string(cols[i]) +
                                  " is not a free vertex (out of range or in the fixed region)");
    if (i && cols[i] == cols[i - 1])
      throw std::invalid_argument("contactable vertex " + std::to_string(cols[i]) + " is listed twice");
  }
  if (cols.empty()) throw std::invalid_argument("the contactable region selects no free vertex");
  const int n = static_cast<int>(cols.size());
  if (plan.shards && (plan.shard < 0 || plan.shard >= plan.shards || plan.shards > n))
    throw std::invalid_argument("shard " + std::to_string(plan.shard) + "/" + std::to_string(plan.shards) +
                                " does not exist for " + std::to_string(n) + " column vertices");
  const auto [first, last] = column_range(plan, n);
  if (first < 0 || first >= last || last > n)
    throw std::invalid_argument("column range " + std::to_string(first) + ":" + std::to_string(last) +
                                " is empty or outside the " + std::to_string(n) + " column vertices [0, " +
                                std::to_string(n) + ")");
  return cols;
}

std::pair<int, int> column_range(const ColumnPlan& plan, int n) {
  if (plan.shards > 0)
    return {static_cast<int>(static_cast<long>(n) * plan.shard / plan.shards),
            static_cast<int>(static_cast<long>(n) * (plan.shard + 1) / plan.shards)};
  return {plan.first, plan.last < 0 ? n : plan.last};
}

void apply_columns(GFModel& model, const ColumnPlan& plan) {
  std::vector<int> cols = resolve_columns(plan, model);
  model.columns = cols.size() == model.free.size() ? std::vector<int>{} : std::move(cols);
  derive_indices(model);
}

ColumnRunStats run_columns(
    GFModel& model, const ColumnPlan& plan, int block_vertices, GFPrecision precision,
    const std::function<void(int, int)>& progress,
    const std::function<void(const std::vector<int>&, Eigen::MatrixXd&, Eigen::MatrixXd&)>& solve) {
  if (block_vertices < 1) throw std::invalid_argument("block size must be >= 1 vertex");
  const std::vector<int>& cols = model.columns.empty() ? model.free : model.columns;
  const int n = static_cast<int>(cols.size());
  const auto [first, last] = column_range(plan, n);
  const Eigen::Index np3 = 3 * static_cast<Eigen::Index>(model.free.size());
  const Eigen::Index nu3 = 3 * static_cast<Eigen::Index>(model.fixed.size());
  Eigen::MatrixXf pp_f, up_f;
  Eigen::MatrixXd pp_d, up_d;
  const bool keep = !plan.sink, f32 = precision == GFPrecision::Float32;
  // Kept in memory: only the column list's columns (a contactable subset stays small).
  const Eigen::Index nc3 = 3 * static_cast<Eigen::Index>(n);
  if (keep && f32) pp_f.setZero(np3, nc3), up_f.setZero(nu3, nc3);
  if (keep && !f32) pp_d.setZero(np3, nc3), up_d.setZero(nu3, nc3);
  if (plan.start) plan.start(model);
  ColumnRunStats stats;
  int done_count = 0;
  for (int i = first; i < last;) {
    if (plan.done && plan.done(i)) {
      ++stats.resumed, ++done_count, ++i;
      continue;
    }
    std::vector<int> block;
    const int b0 = i;
    while (i < last && static_cast<int>(block.size()) < block_vertices && !(plan.done && plan.done(i)))
      block.push_back(cols[i++]);
    Eigen::MatrixXd pp, up;
    solve(block, pp, up);
    if (plan.sink) {
      plan.sink(b0, pp, up);
    } else {
      for (size_t b = 0; b < block.size(); ++b) {
        const Eigen::Index c = 3 * static_cast<Eigen::Index>(b0 + b);  // position in the column list
        if (f32) pp_f.middleCols<3>(c) = pp.middleCols<3>(3 * b).cast<float>(), up_f.middleCols<3>(c) = up.middleCols<3>(3 * b).cast<float>();
        else pp_d.middleCols<3>(c) = pp.middleCols<3>(3 * b), up_d.middleCols<3>(c) = up.middleCols<3>(3 * b);
      }
    }
    stats.computed += static_cast<int>(block.size());
    done_count += static_cast<int>(block.size());
    if (progress) progress(3 * done_count, 3 * (last - first));
  }
  if (progress && stats.computed == 0) progress(3 * done_count, 3 * (last - first));
  if (keep) {
    std::vector<int> pos;
    for (int v : cols) pos.push_back(model.free_index()[v]);
    const std::vector<Eigen::Index> at = scalar_indices(pos);  // ascending: cols and free are sorted
    if (f32) {
      model.xi_pp = GFMatrix::with_columns(std::move(pp_f), at, np3);
      model.xi_up = GFMatrix::with_columns(std::move(up_f), at, np3);
    } else {
      model.xi_pp = GFMatrix::with_columns(std::move(pp_d), at, np3);
      model.xi_up = GFMatrix::with_columns(std::move(up_d), at, np3);
    }
  }
  return stats;
}

}  // namespace deformable_gf
