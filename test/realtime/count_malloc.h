// Heap allocations made by this thread between construction and count().
#pragma once

namespace deformable_gf::test {

class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  long count() const;
};

}  // namespace deformable_gf::test
