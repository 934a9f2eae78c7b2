#pragma once
/// @file
/// Ipopt (interior point, Debian's 3.11 with MUMPS) behind octane's NLP interface.
///
/// @code
///   octane::solvers::IpoptSettings settings;
///   settings.tolerance = 1e-9;
///   octane::solvers::IpoptSolver ipopt(settings);
///   octane::NlpResult result = ipopt.solve(nlp);
///   if (result.status != octane::SolveStatus::Success) std::cerr << result.solver_status;
/// @endcode
/// Statuses: Solve_Succeeded, Solved_To_Acceptable_Level and Feasible_Point_Found -> Success;
/// Infeasible_Problem_Detected -> Infeasible; Maximum_Iterations_Exceeded and
/// Maximum_CpuTime_Exceeded -> MaxIterations; Invalid_Problem_Definition, Invalid_Option and
/// Not_Enough_Degrees_Of_Freedom -> InvalidInput; every other return -> NumericalError. Ipopt's
/// own name is kept in NlpResult::solver_status. An exception thrown by the problem during a
/// solve stops Ipopt and is rethrown from solve().

#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "octane/core/nlp.hpp"

namespace octane::solvers {

/// Which Hessian of the Lagrangian Ipopt uses.
enum class IpoptHessian {
  Automatic,      ///< exact when the problem declares one, limited-memory (L-BFGS) otherwise
  Exact,          ///< the problem's exact Hessian (octane::Error at solve() if it has none)
  LimitedMemory,  ///< Ipopt's limited-memory quasi-Newton approximation
};

/// Ipopt's barrier-parameter update ("mu_strategy").
enum class IpoptMuStrategy { Monotone, Adaptive };

/// Any Ipopt option by its Ipopt name ("nlp_scaling_method", "bound_push", "mu_oracle", ...).
/// The value's type must match the option's registered type (string, integer or number); a
/// string value is also accepted for an integer or number option when it parses as one (so that
/// options read from text keep their meaning), and an integer for a number option.
struct IpoptOption {
  std::string name;
  std::variant<std::string, long, double> value;
};

/// The registered type of an Ipopt option.
enum class IpoptOptionType { String, Integer, Number };

/// Every option Ipopt registers (the names IpoptOption accepts), sorted.
std::vector<std::string> ipoptOptionNames();
/// The type of a registered option; octane::Error naming the option when Ipopt has none of
/// that name.
IpoptOptionType ipoptOptionType(const std::string& name);

/// Typed Ipopt options; each maps onto the Ipopt option named in its comment. Anything else
/// goes through `options`, and an options file through `options_file`.
struct IpoptSettings {
  double tolerance = 1e-8;             ///< "tol": relative KKT tolerance
  double constraint_tolerance = 1e-8;  ///< "constr_viol_tol": absolute constraint violation
  double acceptable_tolerance = 1e-6;  ///< "acceptable_tol"
  int max_iterations = 3000;           ///< "max_iter" (>= 0)
  double max_cpu_time = 1e6;           ///< "max_cpu_time", seconds
  IpoptHessian hessian = IpoptHessian::Automatic;  ///< "hessian_approximation"
  int limited_memory_history = 6;                  ///< "limited_memory_max_history"
  int print_level = 0;                             ///< "print_level" in [0, 12]; 0 = silent
  IpoptMuStrategy mu_strategy = IpoptMuStrategy::Monotone;  ///< "mu_strategy"
  /// "warm_start_init_point": start from the problem's initial guess and the multipliers of the
  /// NlpResult passed to solve() (when it holds multipliers of a problem of the same size).
  bool warm_start = false;
  double warm_start_bound_push = 1e-9;       ///< "warm_start_bound_push"
  double warm_start_mult_bound_push = 1e-9;  ///< "warm_start_mult_bound_push"
  double mu_init = 0.1;                      ///< "mu_init" (warm starts use a small one, e.g. 1e-6)
  /// "linear_solver": Debian's Ipopt is built with MUMPS only, so "mumps" is the one accepted.
  std::string linear_solver = "mumps";
  /// Further Ipopt options, applied after the typed fields above (so they override them), in
  /// order. The IpoptSolver constructor checks every name against Ipopt's registered options
  /// and every value against its type and range: octane::Error naming the option otherwise.
  std::vector<IpoptOption> options;
  /// An Ipopt options file (the "ipopt.opt" format: one "name value" per line). Empty (the
  /// default): no file is read, not even an ipopt.opt in the working directory. Otherwise the
  /// file must exist (octane::Error naming it); Ipopt reads it after every option above, so
  /// its values take precedence.
  std::string options_file;

  /// Throws octane::Error naming the field and what was expected.
  void validate() const;
};

class IpoptSolver final : public NlpSolver {
 public:
  /// Validates the settings and creates the Ipopt application once.
  explicit IpoptSolver(const IpoptSettings& settings = {});
  ~IpoptSolver() override;
  IpoptSolver(const IpoptSolver&) = delete;
  IpoptSolver& operator=(const IpoptSolver&) = delete;

  const IpoptSettings& settings() const noexcept { return settings_; }

 protected:
  void doSolve(NlpProblem& problem, NlpResult& result) override;

 private:
  struct Impl;
  IpoptSettings settings_;
  std::unique_ptr<Impl> impl_;
};

/// The two Ipopt solvers of a warm-started MPC (e.g. formulations::MultipleShootingController):
/// `cold` for the first sample (and after a failure), `warm` for the samples that start from the
/// shifted previous solution and its multipliers.
struct IpoptMpcSolvers {
  std::unique_ptr<NlpSolver> cold;
  std::unique_ptr<NlpSolver> warm;
};

/// cold: IpoptSettings{} with tol = constr_viol_tol = tolerance and max_iter = max_iterations;
/// warm: the same with warm_start = true and mu_init = warm_start_mu. Throws octane::Error
/// naming the IpoptSettings field for a bad value.
/// @code
///   auto ipopt = octane::solvers::makeIpoptMpcSolvers(1e-6, 200, 1e-6);
///   MultipleShootingController mpc("DMS", ocp, std::move(ipopt.cold), {}, {}, std::move(ipopt.warm));
/// @endcode
IpoptMpcSolvers makeIpoptMpcSolvers(double tolerance = 1e-6, int max_iterations = 200,
                                    double warm_start_mu = 1e-6);

}  // namespace octane::solvers
