// Cache of capacitance inverses keyed by their node set (thesis 2.3.8): contact
// sequences revisit sets, and a cached inverse near the wanted set is a cheap
// starting point for updating. The few most recently used entries form a nursery that
// is never evicted (they are the best updating candidates under temporal coherence,
// thesis 2.3.8); the other entries are bounded in memory and evicted least recently
// used first. Total memory <= max_bytes + the nursery's entries.
#pragma once

#include <Eigen/Core>
#include <list>
#include <map>
#include <vector>

#include "deformable_gf/capacitance/principal_inverse.h"

namespace deformable_gf {

class InverseCache {
 public:
  struct Entry {
    std::vector<Eigen::Index> order;  ///< index set in the inverse's row order
    Eigen::MatrixXd inverse;
    size_t bytes() const { return sizeof(double) * inverse.size() + sizeof(Eigen::Index) * order.size(); }
  };
  struct Counters {
    long hits = 0;          ///< exact set found
    long near_hits = 0;     ///< updated from a cached neighbour
    long misses = 0;        ///< neither
    long evictions = 0;
  };

  /// `max_bytes`: bound on the entries outside the nursery; `nursery_entries`: how many
  /// of the most recently used entries are never evicted.
  explicit InverseCache(size_t max_bytes = 64u << 20, size_t nursery_entries = 8);

  /// The entry for exactly this set (any order), or nullptr. Counts a hit and promotes it.
  const Entry* find_exact(const std::vector<Eigen::Index>& indices);

  /// The entry from which updating to `target` is predicted cheapest, if cheaper than
  /// `bound` seconds (its cost in *cost); nullptr otherwise.
  const Entry* best_start(const std::vector<Eigen::Index>& target, const PrincipalInverse& predictor,
                          double bound, double* cost);

  /// Stores a copy (replacing an entry of the same set) and evicts down to the bound.
  void insert(const std::vector<Eigen::Index>& order, const Eigen::Ref<const Eigen::MatrixXd>& inverse);

  /// Drops every entry whose set contains `index` (its meaning changed).
  void erase_containing(Eigen::Index index);
  /// Drops every entry (the matrix they invert changed).
  void clear() {
    lru_.clear();
    index_.clear();
    bytes_ = 0;
  }

  void count_near_hit() { ++counters_.near_hits; }
  void count_miss() { ++counters_.misses; }
  const Counters& counters() const { return counters_; }
  size_t bytes() const { return bytes_; }                 ///< all entries
  size_t bytes_beyond_nursery() const;                   ///< the bounded part
  size_t entries() const { return lru_.size(); }
  size_t max_bytes() const { return max_bytes_; }

 private:
  using List = std::list<Entry>;
  static std::vector<Eigen::Index> key(const std::vector<Eigen::Index>& indices);
  void evict();

  size_t max_bytes_, nursery_entries_, bytes_ = 0;
  List lru_;  // front = most recently used; the first nursery_entries_ are the nursery
  std::map<std::vector<Eigen::Index>, List::iterator> index_;
  Counters counters_;
};

}  // namespace deformable_gf
