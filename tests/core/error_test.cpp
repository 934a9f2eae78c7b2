#include "octane/core/error.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "octane/core/constraint.hpp"

namespace {

using octane::Vector;

TEST(FormatNumber, PrintsSixSignificantDigitsNotFixedPoint) {
  EXPECT_EQ(octane::formatNumber(1e-10), "1e-10");
  EXPECT_EQ(octane::formatNumber(0.001), "0.001");
  EXPECT_EQ(octane::formatNumber(-2.5), "-2.5");
  EXPECT_EQ(octane::formatNumber(1234567.0), "1.23457e+06");
  EXPECT_EQ(octane::formatNumber(0.0), "0");
  EXPECT_EQ(octane::formatNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(octane::formatNumber(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(octane::formatNumber(std::numeric_limits<double>::quiet_NaN()).find("nan"), 0u);
}

TEST(FormatNumber, SmallValuesInMessagesAreNotPrintedAsZero) {
  // A bound pair of 2e-7 > 1e-7: std::to_string would print "[0.000000, 0.000000]".
  try {
    octane::InputBounds("tiny", 1, Vector::Constant(1, 2e-7), Vector::Constant(1, 1e-7));
    FAIL() << "expected octane::Error";
  } catch (const octane::Error& e) {
    EXPECT_NE(std::string(e.what()).find("[2e-07, 1e-07]"), std::string::npos) << e.what();
  }
}

}  // namespace
