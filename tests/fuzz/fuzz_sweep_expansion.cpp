// Fuzz target: sweep expansion and `--set` parsing. The input is an experiment file, optionally
// followed by a line "--- set" and one `--set` argument per line. The file is read as a sweep
// with those arguments and expanded (at most a few hundred points, so that an input is fast),
// and each argument is applied as an override on its own. Every input must end in a clean
// octane::Error or a result: any other exception, a crash, a hang or a leak is a finding
// (docs/reliability.md).
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "octane/core/error.hpp"
#include "octane/experiments/batch/sweep.hpp"
#include "octane/experiments/harness/config.hpp"
#include "octane/experiments/harness/overrides.hpp"

namespace ex = octane::experiments;

namespace {

constexpr std::size_t kMaxFuzzPoints = 256;

void expand(const std::string& file, const std::vector<std::string>& sets) {
  try {
    const ex::TomlValue root = ex::parseTomlText(file, "fuzz/sweep.toml");
    const ex::SweepSpec spec = ex::loadSweep(root, "fuzz/sweep.toml", sets, kMaxFuzzPoints);
    ex::expandSweep(spec, "fuzz");
  } catch (const octane::Error&) {
    // The expected outcome of a bad file or argument.
  }
  for (const auto& set : sets) {
    try {
      ex::TomlValue root = ex::parseTomlText(file, "fuzz/sweep.toml");
      ex::applyOverrides(root, {set});
    } catch (const octane::Error&) {
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string marker = "\n--- set\n";
  const auto at = text.find(marker);
  std::vector<std::string> sets;
  if (at != std::string::npos) {
    std::istringstream lines(text.substr(at + marker.size()));
    for (std::string line; std::getline(lines, line);) {
      if (!line.empty()) sets.push_back(line);
    }
  }
  expand(text.substr(0, at), sets);
  return 0;
}
