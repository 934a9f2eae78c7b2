// The limits of experiment files (docs/reliability.md): each hostile file of issue 28 is refused
// before the work starts, with a message naming the file, the key or line and the limit.

#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "config_files.hpp"
#include "octane/core/error.hpp"
#include "octane/experiments/builtin/builtin_types.hpp"
#include "octane/experiments/harness/config.hpp"
#include "octane/experiments/harness/experiment.hpp"
#include "octane/experiments/harness/overrides.hpp"

namespace octane::experiments {
namespace {

using test::kSmallConfig;
using test::replaced;
using test::TempDir;

/// The message of the octane::Error thrown by loading `text` with `sets` (a test failure if
/// none is thrown).
std::string loadError(const std::string& text, const std::vector<std::string>& sets = {}) {
  TempDir dir("limits");
  const auto path = dir.write("hostile.toml", text);
  try {
    loadExperiment(path, sets, builtinRegistry());
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return "";
}

/// Seconds `f` takes.
template <class F>
double seconds(F&& f) {
  const auto start = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

TEST(InputLimits, DeepNestingIsRefusedBeforeToml11RecursesIntoIt) {
  const std::string limit = "nested more than 64 levels deep";
  const std::string brackets = loadError("x = " + std::string(100000, '['));
  EXPECT_NE(brackets.find("hostile.toml:1: " + limit), std::string::npos) << brackets;
  std::string dotted = "[a";
  for (int i = 0; i < 20000; ++i) dotted += ".a";
  EXPECT_NE(loadError(dotted + "]\nx = 1\n").find(limit), std::string::npos);
  EXPECT_NE(loadError(dotted.substr(1) + " = 1\n").find(limit), std::string::npos);
  std::string inline_tables = "x = ";
  for (int i = 0; i < 50000; ++i) inline_tables += "{a = ";
  EXPECT_NE(loadError(inline_tables + "1").find(limit), std::string::npos);
  // 64 levels are fine for the pre-scan (toml11 then reads them).
  std::string ok = "x = " + std::string(63, '[') + std::string(63, ']') + "\n";
  EXPECT_NO_THROW(parseTomlText(ok, "ok.toml"));
  // Brackets inside strings and comments are not nesting.
  EXPECT_NO_THROW(parseTomlText("x = \"" + std::string(1000, '[') + "\" # " +
                                    std::string(1000, '{') + "\ny = '''\n" +
                                    std::string(1000, '[') + "'''\n",
                                "ok.toml"));
}

TEST(InputLimits, LongArraysAreRefusedOrParsedInLinearTime) {
  // toml11 takes time proportional to a line's length for each value on it: 200,000 numbers on
  // one line took 83.5 s. Refused by the line length.
  std::string line = "[experiment]\nunknown = [";
  for (int i = 0; i < 200000; ++i) line += std::to_string(i) + ", ";
  std::string message;
  EXPECT_LT(seconds([&] { message = loadError(line + "]\n"); }), 1.0);
  EXPECT_NE(message.find("hostile.toml:2: line longer than 4096 bytes"), std::string::npos)
      << message;
  // 2 million numbers one per line (6 MB): refused by the file size; 200,000 (600 KB, 2.65 s to
  // parse) by the number of values, at once.
  std::string column = "x = [\n";
  for (int i = 0; i < 2000000; ++i) column += "1,\n";
  EXPECT_LT(seconds([&] { message = loadError(column + "]\n"); }), 1.0);
  EXPECT_NE(message.find("more than the 4194304 bytes"), std::string::npos) << message;
  column.resize(6 + 3 * 200000);
  EXPECT_LT(seconds([&] { message = loadError(column + "]\n"); }), 1.0);
  EXPECT_NE(message.find(": more than 100000 values (array entries, tables"), std::string::npos)
      << message;
  // Within the limits: 50,000 numbers parse, in time linear in their number.
  std::string allowed = "x = [\n";
  for (int i = 0; i < 50000; ++i) allowed += std::to_string(i) + ",\n";
  TomlValue v;
  EXPECT_LT(seconds([&] { v = parseTomlText(allowed + "]\n", "ok.toml"); }), 5.0);
  EXPECT_EQ(v.as_table().at("x").as_array().size(), 50000u);
}

TEST(InputLimits, FilesLargerThanTheLimitAreRefusedBeforeTheyAreRead) {
  const std::string big(kMaxTomlFileSize + 1, '\n');
  const std::string message = loadError(big);
  EXPECT_NE(message.find("hostile.toml: 4194305 bytes, more than the 4194304 bytes an experiment "
                         "file may have"),
            std::string::npos)
      << message;
}

TEST(InputLimits, IntegersAreRangeCheckedIntoTheirType) {
  const std::string config = replaced(kSmallConfig, "horizon = 200", "horizon = 4294967297");
  const std::string wrapped = loadError(config);  // ran as horizon 1
  EXPECT_NE(wrapped.find("key 'controllers[1].settings.horizon': expected a positive integer of "
                         "at most 2147483647, got 4294967297"),
            std::string::npos)
      << wrapped;
  const std::string max = loadError(
      replaced(kSmallConfig, "horizon = 200", "horizon = 9223372036854775807"));  // "got -1"
  EXPECT_NE(max.find("got 9223372036854775807"), std::string::npos) << max;
  EXPECT_EQ(max.find("got -1"), std::string::npos) << max;
}

TEST(InputLimits, AnIndexTooLargeForAnyArrayIsAClearError) {
  const std::string message =
      loadError(kSmallConfig, {"controllers[99999999999999999999].horizon=1"});  // "stoul"
  EXPECT_NE(message.find("--set controllers[99999999999999999999].horizon=1: key "
                         "'controllers[99999999999999999999].horizon': index "
                         "99999999999999999999 is too large"),
            std::string::npos)
      << message;
  EXPECT_THROW(checkConfigKey("a[18446744073709551616]"), Error);
}

TEST(InputLimits, NamesAreSinglePathComponents) {
  for (const char* name : {"..", "."}) {
    const std::string message = loadError(
        replaced(kSmallConfig, "name = \"small\"", "name = \"" + std::string(name) + "\""));
    EXPECT_NE(message.find("experiment.name: \"" + std::string(name) +
                           "\" is not a folder name of its own"),
              std::string::npos)
        << message;
  }
  for (const char* name : {"..", ".", "a/b", "a\\\\b"}) {
    const std::string message = loadError(
        replaced(kSmallConfig, "name = \"LQR soft\"", "name = \"" + std::string(name) + "\""));
    EXPECT_NE(message.find("key 'controllers[0].name'"), std::string::npos) << message;
  }
  EXPECT_EQ(pathComponentProblem("LQR soft"), "");
  EXPECT_NE(pathComponentProblem(std::string("a\0b", 3)), "");
  EXPECT_NE(pathComponentProblem(""), "");
}

TEST(InputLimits, RunsLongerThanTheStepLimitAreRefusedBeforeAnyAllocation) {
  const std::string message =
      loadError(replaced(kSmallConfig, "duration = 1.0", "duration = 1000000.0"));  // 1e8 steps
  EXPECT_NE(message.find("experiment.duration / experiment.dt: 1e+08 steps, more than "
                         "the 10000000 a run may have"),
            std::string::npos)
      << message;
}

}  // namespace
}  // namespace octane::experiments
