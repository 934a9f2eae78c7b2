#include "octane/experiments/records/dump_attachment.hpp"

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <utility>

namespace octane::experiments {

namespace {

/// One DumpWriter per run, in the run's folder.
class DumpAttachment final : public RunAttachment {
 public:
  DumpAttachment(DumpSettings settings, nlohmann::json context)
      : settings_(std::move(settings)), context_(std::move(context)) {}

  SolveObserver* beginRun(const std::string& /*controller*/,
                          const std::filesystem::path& run_dir) override {
    writer_.emplace(run_dir / "dumps", settings_, context_);
    const bool dumping = settings_.failures || settings_.every > 0 || !settings_.samples.empty();
    return dumping ? &*writer_ : nullptr;
  }

  std::vector<std::filesystem::path> endRun(nlohmann::json& run) override {
    std::vector<std::filesystem::path> files;
    if (!writer_) return files;
    if (!writer_->files().empty() || writer_->skipped() > 0) {
      nlohmann::json written = nlohmann::json::array();
      for (const auto& f : writer_->files()) {
        written.push_back("dumps/" + f.filename().string());
        files.push_back(std::filesystem::path("dumps") / f.filename());
      }
      run["dumps"] = {{"files", written}, {"not_written", writer_->skipped()}};
      if (!writer_->error().empty()) run["dumps"]["error"] = writer_->error();
    }
    writer_.reset();
    return files;
  }

 private:
  DumpSettings settings_;
  nlohmann::json context_;
  std::optional<DumpWriter> writer_;
};

}  // namespace

DumpSettings readDumpSettings(ConfigNode& dump) {
  DumpSettings d;
  d.failures = dump.boolean("failures", d.failures);
  const long every = dump.integer("every", 0);
  if (every < 0 || every > std::numeric_limits<int>::max()) {
    throw dump.error(
        "every", "expected an integer >= 0 (0: no periodic dumps), got " + std::to_string(every));
  }
  d.every = static_cast<int>(every);
  for (double v : dump.vector("samples", -1, Vector())) {
    if (!(v >= 0.0) || v != std::floor(v) || v > std::numeric_limits<int>::max()) {
      std::ostringstream got;
      got << v;
      throw dump.error("samples", "expected sample numbers (integers >= 0), got " + got.str());
    }
    d.samples.push_back(static_cast<int>(v));
  }
  const long max_files = dump.integer("max_files", d.max_files);
  if (max_files < 0 || max_files > std::numeric_limits<int>::max()) {
    throw dump.error("max_files", "expected an integer >= 0, got " + std::to_string(max_files));
  }
  d.max_files = static_cast<int>(max_files);
  return d;
}

void addDumpAttachment(ExperimentRegistry& registry) {
  registry.addAttachment("dump", [](ConfigNode& table, const AttachmentContext& context) {
    return std::make_unique<DumpAttachment>(readDumpSettings(table),
                                            nlohmann::json{{"name", context.experiment},
                                                           {"config_file", context.source.string()},
                                                           {"toml", context.toml}});
  });
}

}  // namespace octane::experiments
