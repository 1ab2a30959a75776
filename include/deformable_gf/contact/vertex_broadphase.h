// Broadphase for node-based contact: the object's rest vertices in Bullet's dynamic
// AABB tree (btDbvt), so that finding the vertices near a tool costs O(log n + k)
// instead of a pass over every vertex. Built once per model and shared, with the other
// per-model data contact needs on every frame (the rest vertex normals).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "deformable_gf/model/gf_model.h"

namespace deformable_gf {

class VertexBroadphase {
 public:
  /// The free vertices of `model` at their rest positions [m].
  explicit VertexBroadphase(const GFModel& model);
  ~VertexBroadphase();
  VertexBroadphase(const VertexBroadphase&) = delete;
  VertexBroadphase& operator=(const VertexBroadphase&) = delete;

  /// Free vertices whose rest position lies in the box [lo - margin, hi + margin] [m],
  /// appended to `out` (unsorted).
  void query(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double margin, std::vector<int>& out) const;

  int num_vertices() const { return n_; }
  /// Area-weighted unit rest normals of every vertex (vertex_normals of the model's mesh).
  const Eigen::Matrix3Xd& rest_normals() const { return normals_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int n_ = 0;
  Eigen::Matrix3Xd normals_;
};

}  // namespace deformable_gf
