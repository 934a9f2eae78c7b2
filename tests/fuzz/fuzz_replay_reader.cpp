// Fuzz target: the reader of problem dumps (`octane replay FILE`). Every input must end in a
// clean octane::Error or a dump that passes LtvQp::validate; any other exception, a crash, a
// hang or a leak is a defect (docs/reliability.md).
#include <cstddef>
#include <cstdint>
#include <string>

#include "octane/core/error.hpp"
#include "octane/experiments/dump.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const octane::experiments::QpDump dump = octane::experiments::readQpDump(text, "fuzz.json");
    dump.qp.validate();  // what the reader returns is always a well-formed QP
  } catch (const octane::Error&) {
    // The expected outcome of a bad file.
  }
  return 0;
}
