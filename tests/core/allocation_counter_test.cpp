#include "octane/testing/allocation_counter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <vector>

namespace {

TEST(AllocationCounter, SeesEigenAndStandardLibraryAllocations) {
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  octane::testing::AllocationCounter count;
  Eigen::VectorXd v(100);  // Eigen allocates through malloc (aligned)
  std::vector<int> w(10);  // operator new
  EXPECT_GE(count.allocations(), 2);
  v.setZero();
  w[0] = 1;
}

TEST(AllocationCounter, CountsNothingForStackWork) {
  Eigen::VectorXd a = Eigen::VectorXd::Ones(8);
  Eigen::VectorXd b = Eigen::VectorXd::Ones(8);
  octane::testing::AllocationCounter count;
  a.noalias() += 2.0 * b;
  EXPECT_EQ(count.allocations(), 0);
}

}  // namespace
