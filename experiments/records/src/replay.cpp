#include "octane/experiments/records/replay.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include "octane/core/error.hpp"
#include "octane/core/nlp_observer.hpp"
#include "octane/experiments/harness/config.hpp"
#include "octane/experiments/harness/experiment.hpp"
#include "octane/experiments/harness/plugin_loader.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/solvers/nlopt/nlopt_solver.hpp"
#include "octane/solvers/qp/ltv_qp_nlp.hpp"
#include "octane/solvers/qp/riccati_ipm.hpp"
#include "octane/solvers/sparse/sparse_kkt_ipm.hpp"

namespace octane::experiments {

ReplayBackend parseReplayBackend(std::string_view name) {
  if (name == "riccati") return ReplayBackend::Riccati;
  if (name == "sparse-kkt") return ReplayBackend::SparseKkt;
  if (name == "ipopt") return ReplayBackend::Ipopt;
  if (name == "nlopt") return ReplayBackend::Nlopt;
  throw Error("--solver: expected riccati, sparse-kkt, ipopt or nlopt, got '" + std::string(name) +
              "'");
}

std::string_view toString(ReplayBackend backend) noexcept {
  switch (backend) {
    case ReplayBackend::Riccati:
      return "riccati";
    case ReplayBackend::SparseKkt:
      return "sparse-kkt";
    case ReplayBackend::Ipopt:
      return "ipopt";
    case ReplayBackend::Nlopt:
      return "nlopt";
  }
  return "riccati";
}

namespace {

double maxDifference(const solvers::QpResult& r, const QpDump& dump) {
  const bool comparable = r.x.rows() == dump.x.rows() && r.x.cols() == dump.x.cols() &&
                          r.u.rows() == dump.u.rows() && r.u.cols() == dump.u.cols();
  if (!comparable) return std::numeric_limits<double>::infinity();
  const double dx = (r.x - dump.x).cwiseAbs().maxCoeff();
  const double du = (r.u - dump.u).cwiseAbs().maxCoeff();
  return std::isfinite(dx) && std::isfinite(du) ? std::max(dx, du)
                                                : std::numeric_limits<double>::infinity();
}

// The QP as an NLP, solved by Ipopt or NLopt: x and u of the result, the NLP's measures.
void solveAsNlp(const QpDump& dump, ReplayBackend backend, ReplayReport& report) {
  solvers::LtvQpNlp nlp(dump.qp);
  std::unique_ptr<NlpSolver> solver;
  const double tol = dump.settings.tol_primal;
  if (backend == ReplayBackend::Ipopt) {
    solvers::IpoptSettings s;
    s.hessian = solvers::IpoptHessian::Exact;
    s.tolerance = std::min(1e-8, tol);
    s.constraint_tolerance = std::min(1e-8, tol);
    s.max_iterations = std::max(3000, dump.settings.max_iterations);
    solver = std::make_unique<solvers::IpoptSolver>(s);
  } else {
    solvers::NloptSettings s;
    s.feasibility_tolerance = std::max(1e-6, tol);
    solver = std::make_unique<solvers::NloptSolver>(s);
  }
  const NlpResult r = solver->solve(nlp);
  report.backend = solver->name();
  report.solver_status = r.solver_status;
  report.status = r.status;
  report.iterations = r.iterations;
  report.primal_residual = r.constraint_violation;
  report.stationarity_residual = 0.0;
  report.duality_gap = 0.0;
  report.objective = r.objective + nlp.constant();
  nlp.unpack(r.x, report.result.x, report.result.u);
  report.result.status = r.status;
  if (r.status != SolveStatus::Success && !r.worst_violation.empty()) {
    report.worst_row = r.worst_violation;
    report.worst_violation = r.constraint_violation;
  }
}

}  // namespace

ReplayReport replayQp(const QpDump& dump, ReplayBackend backend) {
  ReplayReport report;
  if (backend == ReplayBackend::Ipopt || backend == ReplayBackend::Nlopt) {
    solveAsNlp(dump, backend, report);
    report.max_difference = maxDifference(report.result, dump);
    return report;
  }
  solvers::QpSettings settings = dump.settings;
  settings.warm_start = false;
  std::unique_ptr<solvers::LtvQpSolver> solver;
  if (backend == ReplayBackend::Riccati) {
    solver = std::make_unique<solvers::RiccatiIpmSolver>(dump.qp.dims(), settings);
  } else {
    solver = std::make_unique<solvers::SparseKktIpmSolver>(dump.qp.dims(), settings);
  }
  solver->solve(dump.qp, report.result);
  const solvers::QpResult& r = report.result;
  report.backend = std::string(solver->name());
  report.status = r.status;
  report.iterations = r.iterations;
  report.primal_residual = r.primal_residual;
  report.stationarity_residual = r.stationarity_residual;
  report.duality_gap = r.duality_gap;
  report.objective = r.objective;
  report.max_difference = maxDifference(r, dump);
  if (r.status == SolveStatus::Infeasible &&
      r.infeasible_row.kind != solvers::QpRowId::Kind::None) {
    report.worst_row = dump.qp.rowName(r.infeasible_row);
  } else if (r.x.allFinite() && r.u.allFinite()) {
    const solvers::QpViolation v = dump.qp.worstViolation(r.x, r.u);
    if (v.row.kind != solvers::QpRowId::Kind::None) {
      report.worst_row = dump.qp.rowName(v.row);
      report.worst_violation = v.amount;
    }
  }
  return report;
}

std::string ReplayReport::text(const QpDump& dump) const {
  std::ostringstream os;
  os.precision(6);
  const auto& d = dump.qp.dims();
  os << "QP of controller '" << dump.controller << "', sample " << dump.sample << " (t = " << dump.t
     << " s, QP " << dump.qp_iteration << " of the sample"
     << (dump.warm_started ? ", warm-started" : "") << "): N = " << d.N << ", nx = " << d.nx
     << ", nu = " << d.nu << ", ng = " << d.ng << ", ne = " << d.ne << "\n";
  os << "recorded (" << dump.backend << "): " << octane::toString(dump.status) << ", "
     << dump.iterations << " iterations, primal residual " << dump.primal_residual
     << ", stationarity " << dump.stationarity_residual << ", objective " << dump.objective << "\n";
  if (!dump.detail.empty()) os << "  detail: " << dump.detail << "\n";
  os << "replayed (" << backend << "): " << octane::toString(status);
  if (!solver_status.empty()) os << " (" << solver_status << ")";
  if (solver_status.empty()) {
    os << ", " << iterations << " iterations, primal residual " << primal_residual
       << ", stationarity " << stationarity_residual << ", gap " << duality_gap;
  } else {
    os << ", " << iterations << " iterations, constraint violation " << primal_residual;
  }
  os << ", objective " << objective << "\n";
  if (!worst_row.empty()) {
    if (status == SolveStatus::Infeasible) {
      os << "  infeasible: " << worst_row << "\n";
    } else {
      os << "  worst constraint: " << worst_row << " (violated by " << worst_violation << ")\n";
    }
  }
  os << "max |replayed - recorded| over x and u: " << max_difference << "\n";
  return os.str();
}

namespace {

double maxAbsDifference(const Vector& a, const Vector& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  double worst = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (a[i] == b[i]) continue;  // also equal infinities
    const double d = std::abs(a[i] - b[i]);
    if (!std::isfinite(d)) return std::numeric_limits<double>::infinity();
    worst = std::max(worst, d);
  }
  return worst;
}

}  // namespace

NlpReplayReport replayNlp(const NlpDump& dump, const ExperimentRegistry& registry,
                          const ReplayBackend* backend) {
  if (backend != nullptr &&
      (*backend == ReplayBackend::Riccati || *backend == ReplayBackend::SparseKkt)) {
    throw Error(
        "--solver: an NLP dump is re-solved by ipopt or nlopt (or, without --solver, by "
        "the controller's own solver), got '" +
        std::string(toString(*backend)) + "'");
  }
  const auto toml_text = dump.experiment.find("toml");
  if (toml_text == dump.experiment.end() || !toml_text->is_string()) {
    throw Error("NLP dump of controller '" + dump.controller +
                "': key 'experiment.toml': expected the experiment file as text (the replay "
                "rebuilds the controller from it)");
  }
  std::string config_file = "dump/experiment.toml";
  const auto file = dump.experiment.find("config_file");
  if (file != dump.experiment.end() && file->is_string()) config_file = file->get<std::string>();
  const TomlValue root = parseTomlText(toml_text->get<std::string>(), config_file);
  Experiment experiment = loadExperiment(root, config_file, registry);
  Controller* controller = nullptr;
  std::string names;
  for (auto& c : experiment.controllers) {
    if (c->name() == dump.controller) controller = c.get();
    names += (names.empty() ? "" : ", ") + c->name();
  }
  if (controller == nullptr) {
    throw Error("NLP dump: the experiment has no controller '" + dump.controller +
                "' (it has: " + names + ")");
  }
  NlpSampleReplay* replay = controller->nlpSampleReplay();
  if (replay == nullptr) {
    throw Error("NLP dump: controller '" + dump.controller + "' solves no NLP");
  }

  std::unique_ptr<NlpSolver> own;
  if (backend != nullptr && *backend == ReplayBackend::Ipopt) {
    solvers::IpoptSettings s;
    s.max_iterations = 3000;
    own = std::make_unique<solvers::IpoptSolver>(s);
  } else if (backend != nullptr && *backend == ReplayBackend::Nlopt) {
    solvers::NloptSettings s;  // SLSQP
    s.max_evaluations = 5000;
    own = std::make_unique<solvers::NloptSolver>(s);
  }
  NlpReplayReport report;
  replay->resolveSample(dump.input, own.get(), report.result);
  const NlpProblem& nlp = replay->sampleProblem();
  if (nlp.n() != dump.n || nlp.m() != dump.m) {
    throw Error("NLP dump of controller '" + dump.controller + "': the rebuilt NLP has " +
                std::to_string(nlp.n()) + " variables and " + std::to_string(nlp.m()) +
                " constraints, the dump " + std::to_string(dump.n) + " and " +
                std::to_string(dump.m) + " (not the experiment that wrote it?)");
  }
  const NlpResult& r = report.result;
  report.solver = own ? own->name() : dump.solver;
  report.solver_status = r.solver_status;
  report.status = r.status;
  report.iterations = r.iterations;
  report.objective = r.objective;
  report.constraint_violation = r.constraint_violation;
  report.worst_violation = r.worst_violation;
  report.max_difference = maxAbsDifference(r.x, dump.x);
  report.bounds_difference = std::max({maxAbsDifference(nlp.variableLower(), dump.x_lower),
                                       maxAbsDifference(nlp.variableUpper(), dump.x_upper),
                                       maxAbsDifference(nlp.constraintLower(), dump.g_lower),
                                       maxAbsDifference(nlp.constraintUpper(), dump.g_upper)});
  return report;
}

std::string NlpReplayReport::text(const NlpDump& dump) const {
  std::ostringstream os;
  os.precision(6);
  os << "NLP of controller '" << dump.controller << "', sample " << dump.sample
     << " (t = " << dump.t << " s" << (dump.input.warm ? ", warm-started" : ", cold")
     << "): " << dump.n << " variables, " << dump.m << " constraints\n";
  os << "recorded (" << dump.solver << "): " << octane::toString(dump.status) << " ("
     << dump.solver_status << "), " << dump.iterations << " iterations, constraint violation "
     << dump.constraint_violation << ", objective " << dump.objective << "\n";
  if (!dump.worst_violation.empty()) os << "  worst constraint: " << dump.worst_violation << "\n";
  os << "replayed (" << solver << "): " << octane::toString(status) << " (" << solver_status
     << "), " << iterations << " iterations, constraint violation " << constraint_violation
     << ", objective " << objective << "\n";
  if (!worst_violation.empty()) os << "  worst constraint: " << worst_violation << "\n";
  os << "max |replayed - recorded| over the NLP's variables: " << max_difference << "\n";
  if (bounds_difference != 0.0) {
    os << "warning: the rebuilt NLP's bounds differ from the recorded ones by " << bounds_difference
       << " (the experiment does not rebuild the recorded problem)\n";
  }
  return os.str();
}

std::string replayDumpFile(const std::filesystem::path& file, const std::string& solver,
                           const ExperimentRegistry& registry) {
  std::optional<ReplayBackend> backend;
  if (!solver.empty()) backend = parseReplayBackend(solver);
  std::string format;
  const nlohmann::json doc = readDumpDocument(file, format);
  if (format == kNlpDumpFormat) {
    const NlpDump dump = readNlpDump(doc, file.string());
    return replayNlp(dump, registry, backend ? &*backend : nullptr).text(dump);
  }
  const QpDump dump = readQpDump(doc, file.string());
  return replayQp(dump, backend.value_or(ReplayBackend::Riccati)).text(dump);
}

std::vector<std::filesystem::path> dumpPluginPaths(const std::filesystem::path& file) {
  std::string format;
  const nlohmann::json doc = readDumpDocument(file, format);
  if (format != kNlpDumpFormat) return {};
  const NlpDump dump = readNlpDump(doc, file.string());
  const auto toml_text = dump.experiment.find("toml");
  if (toml_text == dump.experiment.end() || !toml_text->is_string()) return {};
  std::string config_file = "dump/experiment.toml";
  const auto name = dump.experiment.find("config_file");
  if (name != dump.experiment.end() && name->is_string()) config_file = name->get<std::string>();
  return pluginPaths(parseTomlText(toml_text->get<std::string>(), config_file), config_file);
}

}  // namespace octane::experiments
