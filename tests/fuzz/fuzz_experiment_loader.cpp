// Fuzz target: the TOML experiment loader. Every input must end in a clean octane::Error or a
// loaded experiment: any other exception escapes (libFuzzer reports it as a crash), and so do a
// crash, a hang or a leak under the fuzzing build's sanitizers (docs/reliability.md).
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "octane/core/error.hpp"
#include "octane/experiments/harness/config.hpp"
#include "octane/experiments/builtin/builtin_types.hpp"
#include "octane/experiments/harness/experiment.hpp"
#include "octane/experiments/rover/registry.hpp"

namespace {

const octane::experiments::ExperimentRegistry& registry() {
  static const octane::experiments::ExperimentRegistry r = [] {
    auto reg = octane::experiments::builtinRegistry();
    octane::experiments::addRoverTypes(reg);
    return reg;
  }();
  return r;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const octane::experiments::TomlValue root =
        octane::experiments::parseTomlText(text, "fuzz/experiment.toml");
    octane::experiments::loadExperiment(root, "fuzz/experiment.toml", registry());
  } catch (const octane::Error&) {
    // The expected outcome of a bad file.
  }
  return 0;
}
