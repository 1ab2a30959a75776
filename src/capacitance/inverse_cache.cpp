#include "deformable_gf/capacitance/inverse_cache.h"

#include <algorithm>

namespace deformable_gf {

InverseCache::InverseCache(size_t max_bytes, size_t nursery_entries)
    : max_bytes_(max_bytes), nursery_entries_(nursery_entries) {}

std::vector<Eigen::Index> InverseCache::key(const std::vector<Eigen::Index>& indices) {
  std::vector<Eigen::Index> k = indices;
  std::sort(k.begin(), k.end());
  return k;
}

const InverseCache::Entry* InverseCache::find_exact(const std::vector<Eigen::Index>& indices) {
  auto it = index_.find(key(indices));
  if (it == index_.end()) return nullptr;
  ++counters_.hits;
  lru_.splice(lru_.begin(), lru_, it->second);  // most recently used
  evict();  // an entry pushed out of the nursery is now bounded (the hit stays: it is in front)
  return &lru_.front();
}

const InverseCache::Entry* InverseCache::best_start(const std::vector<Eigen::Index>& target,
                                                    const PrincipalInverse& predictor, double bound,
                                                    double* cost) {
  const Entry* best = nullptr;
  double best_cost = bound;
  for (const Entry& e : lru_) {
    const double c = predictor.predicted_update_seconds(e.order, target);
    if (c < best_cost) {
      best_cost = c;
      best = &e;
    }
  }
  if (cost) *cost = best_cost;
  return best;
}

void InverseCache::insert(const std::vector<Eigen::Index>& order, const Eigen::Ref<const Eigen::MatrixXd>& inverse) {
  if (max_bytes_ == 0) return;
  std::vector<Eigen::Index> k = key(order);
  auto it = index_.find(k);
  if (it != index_.end()) {
    bytes_ -= it->second->bytes();
    lru_.erase(it->second);
    index_.erase(it);
  }
  Entry e{order, Eigen::MatrixXd(inverse)};
  if (e.bytes() > max_bytes_) return;  // larger than the whole cache
  bytes_ += e.bytes();
  lru_.push_front(std::move(e));
  index_[std::move(k)] = lru_.begin();
  evict();
}

void InverseCache::erase_containing(Eigen::Index index) {
  for (auto it = lru_.begin(); it != lru_.end();) {
    if (std::find(it->order.begin(), it->order.end(), index) != it->order.end()) {
      bytes_ -= it->bytes();
      index_.erase(key(it->order));
      it = lru_.erase(it);
    } else {
      ++it;
    }
  }
}

void InverseCache::evict() {
  // The nursery (the nursery_entries_ most recently used) is spared; the rest is
  // bounded by max_bytes_, least recently used evicted first.
  while (lru_.size() > nursery_entries_ && bytes_beyond_nursery() > max_bytes_) {
    auto v = std::prev(lru_.end());
    bytes_ -= v->bytes();
    index_.erase(key(v->order));
    lru_.erase(v);
    ++counters_.evictions;
  }
}

size_t InverseCache::bytes_beyond_nursery() const {
  size_t b = bytes_;
  size_t k = 0;
  for (auto it = lru_.begin(); it != lru_.end() && k < nursery_entries_; ++it, ++k) b -= it->bytes();
  return b;
}

}  // namespace deformable_gf
