#pragma once
/// @file
/// Counts heap allocations made by this process while a scope is active. The test-support library
/// interposes malloc, calloc, realloc, aligned_alloc, posix_memalign and memalign (glibc), so
/// allocations by Eigen, the standard library and operator new are all seen. Under
/// AddressSanitizer (`make sanitize`) it counts through the sanitizer allocator's malloc hook
/// instead, which sees the same allocations.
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

/// True when counting is active (interposition on glibc, or the sanitizer's hook; the tests assert it).
bool allocationCountingWorks();

}  // namespace octane::testing
