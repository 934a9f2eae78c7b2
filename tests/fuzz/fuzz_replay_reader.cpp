// Fuzz target: the readers of problem dumps (`octane replay FILE`), QP and NLP. Every input must
// end in a clean octane::Error or a dump whose parts fit together (a QP that passes
// LtvQp::validate; an NLP sample whose vectors have the sizes its dimensions give); any other
// exception, a crash, a hang or a leak is a defect (docs/reliability.md).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "octane/core/error.hpp"
#include "octane/experiments/records/dump.hpp"

namespace {

bool isNlpDump(const std::string& text) {
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!doc.is_object()) return false;
  const auto f = doc.find("format");
  return f != doc.end() && f->is_string() &&
         f->get<std::string>() == octane::experiments::kNlpDumpFormat;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace ex = octane::experiments;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    if (isNlpDump(text)) {
      const ex::NlpDump d = ex::readNlpDump(nlohmann::json::parse(text), "fuzz.json");
      const auto& in = d.input;
      const bool fits =
          in.initial_guess.size() == d.n && d.x.size() == d.n && in.z_lower0.size() == d.n &&
          in.z_upper0.size() == d.n && d.x_lower.size() == d.n && d.x_upper.size() == d.n &&
          in.lambda0.size() == d.m && d.g_lower.size() == d.m && d.g_upper.size() == d.m &&
          in.x_ref.rows() == in.state.size() && in.x_ref.cols() == in.u_ref.cols() + 1;
      if (!fits) std::abort();  // the reader returned parts that do not fit together
    } else {
      const ex::QpDump dump = ex::readQpDump(text, "fuzz.json");
      dump.qp.validate();  // what the reader returns is always a well-formed QP
    }
  } catch (const octane::Error&) {
    // The expected outcome of a bad file.
  }
  return 0;
}
