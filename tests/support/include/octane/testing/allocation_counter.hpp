#pragma once
/// @file
/// Counts heap allocations made by this process while a scope is active. The test-support library
/// interposes malloc, calloc, realloc, aligned_alloc, posix_memalign and memalign (glibc), so
/// allocations by Eigen, the standard library and operator new are all seen.
///
/// @code
///   octane::testing::AllocationCounter count;
///   model.calcDiff(x, u, *ws);
///   EXPECT_EQ(count.allocations(), 0);
/// @endcode

namespace octane::testing {

class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  /// Allocations since construction (or the last reset()).
  long allocations() const;
  void reset();

 private:
  long start_;
};

/// True when the malloc interposition is active (it is on glibc; the tests assert it).
bool allocationCountingWorks();

}  // namespace octane::testing
