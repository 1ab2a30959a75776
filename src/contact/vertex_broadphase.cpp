#include "deformable_gf/contact/vertex_broadphase.h"

#include <BulletCollision/BroadphaseCollision/btDbvt.h>

#include <cstdint>

namespace deformable_gf {

struct VertexBroadphase::Impl {
  btDbvt tree;
};

VertexBroadphase::VertexBroadphase(const GFModel& m)
    : impl_(std::make_unique<Impl>()), n_(m.num_vertices()), normals_(vertex_normals(m.mesh)) {
  const double L = m.length_scale_m;
  for (int v : m.free) {
    const btVector3 x(L * m.mesh.vertices(0, v), L * m.mesh.vertices(1, v), L * m.mesh.vertices(2, v));
    impl_->tree.insert(btDbvtVolume::FromCR(x, 0), reinterpret_cast<void*>(static_cast<std::intptr_t>(v)));
  }
  impl_->tree.optimizeTopDown();
}

VertexBroadphase::~VertexBroadphase() = default;

void VertexBroadphase::query(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double margin,
                             std::vector<int>& out) const {
  struct Collect : btDbvt::ICollide {
    std::vector<int>* out;
    void Process(const btDbvtNode* leaf) override {
      out->push_back(static_cast<int>(reinterpret_cast<std::intptr_t>(leaf->data)));
    }
  } collect;
  collect.out = &out;
  const btDbvtVolume box = btDbvtVolume::FromMM(btVector3(lo.x() - margin, lo.y() - margin, lo.z() - margin),
                                                btVector3(hi.x() + margin, hi.y() + margin, hi.z() + margin));
  impl_->tree.collideTV(impl_->tree.m_root, box, collect);
}

}  // namespace deformable_gf
