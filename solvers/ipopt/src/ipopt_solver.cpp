#include "octane/solvers/ipopt/ipopt_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <sstream>

// Ipopt's headers are not warning-clean under -Wextra -Wpedantic; they are third-party code.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Woverloaded-virtual"
#include <IpIpoptApplication.hpp>
#include <IpRegOptions.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#pragma GCC diagnostic pop

#include "octane/core/error.hpp"

namespace octane::solvers {
namespace {

using Ipopt::Index;
using Ipopt::Number;
using ConstMap = Eigen::Map<const Eigen::VectorXd>;
using MutMap = Eigen::Map<Eigen::VectorXd>;

const char* returnName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    case Ipopt::Internal_Error:
      return "Internal_Error";
  }
  return "unknown Ipopt return status";
}

SolveStatus mapStatus(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
    case Ipopt::Feasible_Point_Found:
      return SolveStatus::Success;
    case Ipopt::Infeasible_Problem_Detected:
      return SolveStatus::Infeasible;
    case Ipopt::Maximum_Iterations_Exceeded:
    case Ipopt::Maximum_CpuTime_Exceeded:
      return SolveStatus::MaxIterations;
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
    case Ipopt::Invalid_Problem_Definition:
    case Ipopt::Invalid_Option:
      return SolveStatus::InvalidInput;
    default:
      return SolveStatus::NumericalError;
  }
}

/// The TNLP Ipopt calls back into: forwards to the NlpProblem and writes the final iterate into
/// the NlpResult. Exceptions from the problem must not cross Ipopt's C++ frames, so they are kept
/// and rethrown after the solve.
class TnlpAdapter final : public Ipopt::TNLP {
 public:
  TnlpAdapter(NlpProblem& problem, NlpResult& result, bool exact_hessian, bool warm_start)
      : problem_(problem),
        result_(result),
        exact_hessian_(exact_hessian),
        warm_start_(warm_start) {}

  std::exception_ptr error() const { return error_; }
  int lastIteration() const { return last_iteration_; }
  bool finalized() const { return finalized_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = problem_.n();
    m = problem_.m();
    nnz_jac_g = problem_.jacobianPattern().nnz();
    nnz_h_lag = exact_hessian_ ? problem_.hessianPattern().nnz() : 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    MutMap(x_l, n) = problem_.variableLower();
    MutMap(x_u, n) = problem_.variableUpper();
    MutMap(g_l, m) = problem_.constraintLower();
    MutMap(g_u, m) = problem_.constraintUpper();
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U,
                          Index m, bool init_lambda, Number* lambda) override {
    if (init_x) MutMap(x, n) = problem_.initialGuess();
    if (init_z || init_lambda) {
      // Only reached with warm_start_init_point = yes; without stored multipliers start at zero
      // (lambda) and one (z), Ipopt's own cold defaults.
      const bool have = warm_start_ && result_.has_multipliers;
      if (init_z) {
        MutMap(z_L, n) = have ? Vector(result_.z_lower) : Vector::Ones(n);
        MutMap(z_U, n) = have ? Vector(result_.z_upper) : Vector::Ones(n);
      }
      if (init_lambda) MutMap(lambda, m) = have ? Vector(result_.lambda) : Vector::Zero(m);
    }
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& obj_value) override {
    return guard([&] { obj_value = problem_.objective(ConstMap(x, n)); });
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad_f) override {
    return guard([&] { problem_.gradient(ConstMap(x, n), MutMap(grad_f, n)); });
  }

  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    return guard([&] { problem_.constraints(ConstMap(x, n), MutMap(g, m)); });
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index, Index nele_jac, Index* iRow, Index* jCol,
                  Number* values) override {
    if (values == nullptr) {
      const SparsityPattern& p = problem_.jacobianPattern();
      for (Index k = 0; k < nele_jac; ++k) {
        iRow[k] = p.rows[static_cast<std::size_t>(k)];
        jCol[k] = p.cols[static_cast<std::size_t>(k)];
      }
      return true;
    }
    return guard([&] { problem_.jacobianValues(ConstMap(x, n), MutMap(values, nele_jac)); });
  }

  bool eval_h(Index n, const Number* x, bool, Number obj_factor, Index m, const Number* lambda,
              bool, Index nele_hess, Index* iRow, Index* jCol, Number* values) override {
    if (!exact_hessian_) return false;
    if (values == nullptr) {
      const SparsityPattern& p = problem_.hessianPattern();
      for (Index k = 0; k < nele_hess; ++k) {
        iRow[k] = p.rows[static_cast<std::size_t>(k)];
        jCol[k] = p.cols[static_cast<std::size_t>(k)];
      }
      return true;
    }
    return guard([&] {
      problem_.hessianValues(ConstMap(x, n), obj_factor, ConstMap(lambda, m),
                             MutMap(values, nele_hess));
    });
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number* g, const Number* lambda,
                         Number obj_value, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    result_.x = ConstMap(x, n);
    result_.z_lower = ConstMap(z_L, n);
    result_.z_upper = ConstMap(z_U, n);
    result_.g = ConstMap(g, m);
    result_.lambda = ConstMap(lambda, m);
    result_.objective = obj_value;
    result_.has_multipliers = true;
    finalized_ = true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number,
                             Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    last_iteration_ = iter;
    return !error_;  // stop at once after the problem threw
  }

 private:
  template <class F>
  bool guard(F&& f) {
    try {
      f();
      return true;
    } catch (...) {
      if (!error_) error_ = std::current_exception();
      return false;
    }
  }

  NlpProblem& problem_;
  NlpResult& result_;
  bool exact_hessian_;
  bool warm_start_;
  std::exception_ptr error_;
  int last_iteration_ = 0;
  bool finalized_ = false;
};

std::string formatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

/// Ipopt's registry of options, made once (an application registers all its options when it
/// is created).
Ipopt::SmartPtr<Ipopt::RegisteredOptions> registeredOptions() {
  static const Ipopt::SmartPtr<Ipopt::RegisteredOptions> reg = [] {
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    return app->RegOptions();
  }();
  return reg;
}

IpoptOptionType typeOf(const Ipopt::RegisteredOption& o) {
  switch (o.Type()) {
    case Ipopt::OT_Number:
      return IpoptOptionType::Number;
    case Ipopt::OT_Integer:
      return IpoptOptionType::Integer;
    default:
      return IpoptOptionType::String;
  }
}

const char* typeName(IpoptOptionType t) {
  switch (t) {
    case IpoptOptionType::Number:
      return "a number";
    case IpoptOptionType::Integer:
      return "an integer";
    case IpoptOptionType::String:
      return "a string";
  }
  return "?";
}

/// Sets one option on `opts` after checking its name and type; octane::Error naming it.
void applyOption(Ipopt::OptionsList& opts, const IpoptOption& option) {
  const std::string where = "IpoptSettings.options: Ipopt option '" + option.name + "'";
  const IpoptOptionType type = ipoptOptionType(option.name);
  auto wrong = [&](const std::string& got) {
    return Error(where + ": expected " + typeName(type) + ", got " + got);
  };
  bool ok = false;
  std::string shown;
  if (type == IpoptOptionType::String) {
    const auto* v = std::get_if<std::string>(&option.value);
    if (!v) {
      throw wrong(std::holds_alternative<long>(option.value)
                      ? std::to_string(std::get<long>(option.value))
                      : formatNumber(std::get<double>(option.value)));
    }
    shown = "\"" + *v + "\"";
    ok = opts.SetStringValue(option.name, *v);
  } else if (type == IpoptOptionType::Integer) {
    long value = 0;
    if (const auto* l = std::get_if<long>(&option.value)) {
      value = *l;
    } else if (const auto* d = std::get_if<double>(&option.value)) {
      if (!(std::floor(*d) == *d) || !std::isfinite(*d)) throw wrong(formatNumber(*d));
      value = static_cast<long>(*d);
    } else {
      const std::string& text = std::get<std::string>(option.value);
      std::size_t used = 0;
      try {
        value = std::stol(text, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != text.size()) throw wrong("\"" + text + "\"");
    }
    shown = std::to_string(value);
    ok = opts.SetIntegerValue(option.name, static_cast<Index>(value));
  } else {
    double value = 0.0;
    if (const auto* d = std::get_if<double>(&option.value)) {
      value = *d;
    } else if (const auto* l = std::get_if<long>(&option.value)) {
      value = static_cast<double>(*l);
    } else {
      const std::string& text = std::get<std::string>(option.value);
      std::size_t used = 0;
      try {
        value = std::stod(text, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != text.size()) throw wrong("\"" + text + "\"");
    }
    shown = formatNumber(value);
    ok = opts.SetNumericValue(option.name, value);
  }
  if (!ok) {
    throw Error(where + ": Ipopt rejected the value " + shown +
                " (outside the option's range or not one of its settings)");
  }
}

}  // namespace

std::vector<std::string> ipoptOptionNames() {
  std::vector<std::string> names;
  for (const auto& entry : registeredOptions()->RegisteredOptionsList())
    names.push_back(entry.first);
  std::sort(names.begin(), names.end());
  return names;
}

IpoptOptionType ipoptOptionType(const std::string& name) {
  Ipopt::SmartPtr<const Ipopt::RegisteredOption> o = registeredOptions()->GetOption(name);
  if (!Ipopt::IsValid(o)) {
    throw Error("Ipopt option '" + name +
                "': Ipopt has no option of that name (see "
                "octane::solvers::ipoptOptionNames() or Ipopt's option reference)");
  }
  return typeOf(*o);
}

void IpoptSettings::validate() const {
  auto fail = [](const std::string& field, const std::string& expected, const std::string& got) {
    throw Error("IpoptSettings." + field + ": expected " + expected + ", got " + got);
  };
  requirePositive("IpoptSettings.tolerance", tolerance);
  requirePositive("IpoptSettings.constraint_tolerance", constraint_tolerance);
  requirePositive("IpoptSettings.acceptable_tolerance", acceptable_tolerance);
  requirePositive("IpoptSettings.max_cpu_time", max_cpu_time);
  requirePositive("IpoptSettings.warm_start_bound_push", warm_start_bound_push);
  requirePositive("IpoptSettings.warm_start_mult_bound_push", warm_start_mult_bound_push);
  requirePositive("IpoptSettings.mu_init", mu_init);
  if (max_iterations < 0) fail("max_iterations", "an integer >= 0", std::to_string(max_iterations));
  if (limited_memory_history < 1) {
    fail("limited_memory_history", "an integer >= 1", std::to_string(limited_memory_history));
  }
  if (print_level < 0 || print_level > 12) {
    fail("print_level", "an integer in [0, 12]", std::to_string(print_level));
  }
  if (linear_solver != "mumps") {
    fail("linear_solver", "\"mumps\" (the linear solver Debian's Ipopt is built with)",
         "\"" + linear_solver + "\"");
  }
  for (const IpoptOption& o : options) {
    if (o.name.empty()) fail("options", "option names (non-empty)", "an empty name");
    ipoptOptionType(o.name);  // throws naming an unknown option
  }
  if (!options_file.empty() && !std::filesystem::is_regular_file(options_file)) {
    fail("options_file", "an existing Ipopt options file", "'" + options_file + "' (not found)");
  }
}

struct IpoptSolver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
};

IpoptSolver::IpoptSolver(const IpoptSettings& settings)
    : NlpSolver("ipopt"), settings_(settings), impl_(std::make_unique<Impl>()) {
  settings_.validate();
  impl_->app = IpoptApplicationFactory();
  Ipopt::IpoptApplication& app = *impl_->app;
  Ipopt::SmartPtr<Ipopt::OptionsList> opts = app.Options();
  // Options before Initialize(), so that print_level and the banner apply from the start.
  opts->SetStringValue("sb", "yes");
  opts->SetIntegerValue("print_level", settings_.print_level);
  opts->SetNumericValue("tol", settings_.tolerance);
  opts->SetNumericValue("constr_viol_tol", settings_.constraint_tolerance);
  opts->SetNumericValue("acceptable_tol", settings_.acceptable_tolerance);
  opts->SetIntegerValue("max_iter", settings_.max_iterations);
  opts->SetNumericValue("max_cpu_time", settings_.max_cpu_time);
  opts->SetIntegerValue("limited_memory_max_history", settings_.limited_memory_history);
  opts->SetStringValue(
      "mu_strategy", settings_.mu_strategy == IpoptMuStrategy::Adaptive ? "adaptive" : "monotone");
  opts->SetNumericValue("mu_init", settings_.mu_init);
  opts->SetStringValue("linear_solver", settings_.linear_solver);
  if (settings_.warm_start) {
    opts->SetStringValue("warm_start_init_point", "yes");
    opts->SetNumericValue("warm_start_bound_push", settings_.warm_start_bound_push);
    opts->SetNumericValue("warm_start_mult_bound_push", settings_.warm_start_mult_bound_push);
  }
  for (const IpoptOption& o : settings_.options) applyOption(*opts, o);
  // An empty file name: never read an ipopt.opt lying in the working directory behind our back.
  const Ipopt::ApplicationReturnStatus init = app.Initialize(settings_.options_file);
  if (init != Ipopt::Solve_Succeeded) {
    throw Error(std::string("IpoptSolver: Ipopt failed to initialise (") + returnName(init) + ")" +
                (settings_.options_file.empty()
                     ? std::string()
                     : " reading the options file '" + settings_.options_file + "'"));
  }
}

IpoptSolver::~IpoptSolver() = default;

void IpoptSolver::doSolve(NlpProblem& problem, NlpResult& result) {
  bool exact = problem.hasExactHessian();
  if (settings_.hessian == IpoptHessian::Exact && !exact) {
    throw Error("IpoptSolver: settings.hessian = Exact but NLP '" + problem.name() +
                "' declares no Hessian (use Automatic or LimitedMemory)");
  }
  if (settings_.hessian == IpoptHessian::LimitedMemory) exact = false;
  // A "hessian_approximation" among the pass-through options wins over the typed field.
  for (const IpoptOption& o : settings_.options) {
    if (o.name != "hessian_approximation") continue;
    const std::string& v = std::get<std::string>(o.value);  // checked by applyOption
    if (v == "exact" && !problem.hasExactHessian()) {
      throw Error("IpoptSolver: option hessian_approximation = exact but NLP '" + problem.name() +
                  "' declares no Hessian");
    }
    exact = v == "exact";
  }
  impl_->app->Options()->SetStringValue("hessian_approximation",
                                        exact ? "exact" : "limited-memory");

  Ipopt::SmartPtr<TnlpAdapter> adapter =
      new TnlpAdapter(problem, result, exact, settings_.warm_start);
  const Ipopt::ApplicationReturnStatus status = impl_->app->OptimizeTNLP(adapter);
  if (adapter->error()) std::rethrow_exception(adapter->error());

  result.status = mapStatus(status);
  result.solver_status = returnName(status);
  Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = impl_->app->Statistics();
  result.iterations = Ipopt::IsValid(stats) ? stats->IterationCount() : adapter->lastIteration();
  if (!adapter->finalized()) {
    // Ipopt stopped before it had an iterate (e.g. an invalid problem): report the start point.
    result.x = problem.initialGuess();
    result.objective = problem.objective(result.x);
    problem.constraints(result.x, result.g);
    result.has_multipliers = false;
  }
}

IpoptMpcSolvers makeIpoptMpcSolvers(double tolerance, int max_iterations, double warm_start_mu) {
  IpoptSettings cold;
  cold.tolerance = tolerance;
  cold.constraint_tolerance = tolerance;
  cold.max_iterations = max_iterations;
  IpoptSettings warm = cold;
  warm.warm_start = true;
  warm.mu_init = warm_start_mu;
  IpoptMpcSolvers solvers;
  solvers.cold = std::make_unique<IpoptSolver>(cold);
  solvers.warm = std::make_unique<IpoptSolver>(warm);
  return solvers;
}

}  // namespace octane::solvers
