#pragma once
/// @file
/// Problem dumps: the exact structured QP a controller's solver was given in one sample, or the
/// NLP sample of a multiple-shooting controller, written to a self-describing JSON file that
/// `octane replay` re-solves (docs/reliability.md).
///
/// A dump holds every matrix, bound and name of the LtvQp, x0, the QpSettings, the backend, the
/// controller, sample, time and state, the recorded outcome (status, iterations, residuals,
/// solution, failure detail) and the build. Doubles round-trip exactly: finite values are JSON
/// numbers written with the shortest representation that reads back to the same double,
/// non-finite ones the strings "inf", "-inf" and "nan". Matrices are {"rows", "cols", "data"}
/// with data column-major.
///
/// An NLP dump ("octane-nlp-dump") holds what makes the sample's NLP out of the controller's
/// transcription (state, references at the nodes), the exact start of the solve (primal guess,
/// multipliers), the bounds as solved, the recorded outcome and, under "experiment", the
/// experiment file as loaded (its TOML text): a replay rebuilds the controller from it.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "octane/core/nlp_observer.hpp"
#include "octane/solvers/qp/ltv_qp.hpp"
#include "octane/solvers/qp/qp_observer.hpp"
#include "octane/solvers/qp/qp_solver.hpp"

namespace octane::experiments {

/// [dump] of an experiment file: which samples' problems are written.
struct DumpSettings {
  bool failures = true;      ///< every sample whose solve did not succeed
  int every = 0;             ///< also every k-th sample (0, 1, ...: 0 = none)
  std::vector<int> samples;  ///< also these samples (0-based)
  int max_files = 20;        ///< per run; further dumps are counted, not written (>= 0)
  /// Throws octane::Error naming the first field out of range.
  void validate() const;
};

/// The "format" value of every QP dump.
inline constexpr const char* kQpDumpFormat = "octane-qp-dump";
inline constexpr int kQpDumpVersion = 1;

/// A QP dump read back.
struct QpDump {
  std::string controller;
  int sample = 0;
  double t = 0.0;
  int qp_iteration = 0;
  bool warm_started = false;
  std::string backend;  ///< the recording backend ("riccati_ipm")
  solvers::LtvQp qp{solvers::LtvQpDimensions{}};
  solvers::QpSettings settings;
  // The recorded outcome.
  SolveStatus status = SolveStatus::InvalidInput;
  int iterations = 0;
  double objective = 0.0;
  double primal_residual = 0.0;
  double stationarity_residual = 0.0;
  double duality_gap = 0.0;
  Matrix x, u;  ///< the recorded solution (or last iterate), nx x N+1 and nu x N
  solvers::QpRowId infeasible_row;
  std::string detail;
  nlohmann::json build;       ///< the build that wrote it
  nlohmann::json experiment;  ///< what the writer knew of the experiment (file, name)
};

/// The dump document of one solve; `context` goes in as "experiment".
nlohmann::json qpDumpJson(const solvers::QpSolveRecord& record, const nlohmann::json& context);
/// Reads a dump document. Throws octane::Error starting with `source` and naming the key at
/// fault for anything malformed (wrong format, missing keys, wrong types or sizes).
QpDump readQpDump(const nlohmann::json& doc, const std::string& source);
/// The same from text (a JSON syntax error is an octane::Error too).
QpDump readQpDump(const std::string& text, const std::string& source);
/// The same from a file.
QpDump readQpDumpFile(const std::filesystem::path& path);

/// The "format" value of every NLP dump.
inline constexpr const char* kNlpDumpFormat = "octane-nlp-dump";
inline constexpr int kNlpDumpVersion = 1;

/// An NLP dump read back.
struct NlpDump {
  std::string controller;
  int sample = 0;
  double t = 0.0;
  std::string solver;    ///< the solver that ran ("ipopt")
  int n = 0;             ///< variables
  int m = 0;             ///< constraint rows
  NlpSampleInput input;  ///< state, references, start (the sample as the controller solved it)
  Vector x_lower, x_upper, g_lower, g_upper;  ///< the bounds as solved
  // The recorded outcome.
  SolveStatus status = SolveStatus::InvalidInput;
  std::string solver_status;
  int iterations = 0;
  double objective = 0.0;
  double constraint_violation = 0.0;
  std::string worst_violation;  ///< the constraint the final iterate violates most, by name
  Vector x;                     ///< the recorded final iterate, size n
  nlohmann::json build;
  nlohmann::json experiment;  ///< name, config_file and toml (the experiment as loaded)
};

/// The dump document of one NLP solve; `context` goes in as "experiment".
nlohmann::json nlpDumpJson(const NlpSolveRecord& record, const nlohmann::json& context);
/// Reads an NLP dump document; errors as readQpDump.
NlpDump readNlpDump(const nlohmann::json& doc, const std::string& source);
/// A dump file's document and its "format" (kQpDumpFormat or kNlpDumpFormat): octane::Error
/// naming the file for anything else.
nlohmann::json readDumpDocument(const std::filesystem::path& path, std::string& format);

/// Writes the problems a controller hands over into `directory`
/// (sample_<k>[_qp<i>].json; each file written aside and renamed). Attach it with
/// Controller::setSolveObserver for one run.
class DumpWriter final : public solvers::QpObserver, public NlpObserver {
 public:
  /// `context` is stored in each dump as "experiment" (e.g. the config file and its name).
  DumpWriter(std::filesystem::path directory, DumpSettings settings, nlohmann::json context = {});

  bool wantsSample(int sample) const noexcept override;
  void onQpSolve(const solvers::QpSolveRecord& record) override;
  void onNlpSolve(const NlpSolveRecord& record) override;

  const std::vector<std::filesystem::path>& files() const noexcept { return files_; }
  /// Dumps not written: max_files was reached, or writing failed.
  int skipped() const noexcept { return skipped_; }
  /// The first write error ("" if none): a dump that cannot be written never ends the run.
  const std::string& error() const noexcept { return error_; }

 private:
  void write(int sample, bool failed, const std::function<std::string()>& document);
  std::filesystem::path directory_;
  DumpSettings settings_;
  nlohmann::json context_;
  std::vector<std::filesystem::path> files_;
  int skipped_ = 0;
  std::string error_;
};

}  // namespace octane::experiments
