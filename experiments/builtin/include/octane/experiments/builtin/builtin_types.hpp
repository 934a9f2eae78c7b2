#pragma once
/// @file
/// The generic types of experiment files, which work on every registered model (docs/
/// experiments.md): models "double_integrator", "cart_pole", "urdf"; references "constant" and
/// those of references.hpp ("waypoints", "csv", "step", "sinusoid", "optimal");
/// controllers "lqr", "qlpv_nmpc" (the quasi-LPV NMPC with the linearised realisation) and "dms"
/// (direct multiple shooting with Ipopt or NLopt, RK4 or CVODES), their costs and bounds given
/// in the file; and the [dump] table of the records layer. An application adds its own types to
/// the same registry (the `octane` program adds the paper's rover, experiments/rover).

#include <string>

#include "octane/experiments/harness/config.hpp"
#include "octane/experiments/harness/registry.hpp"
#include "octane/solvers/qp/qp_solver.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"

namespace octane::experiments {

/// Adds the generic types and the [dump] attachment to `registry`.
void addBuiltinTypes(ExperimentRegistry& registry);
/// A registry with the generic types only.
ExperimentRegistry builtinRegistry();

/// The CVODES keys of a controller that integrates its model by CVODES (the types dms and
/// rover_dms): rtol, atol, method = "bdf" | "adams", corrector = "newton" | "fixed_point",
/// sensitivity_error_control. A key that is absent keeps its value in `defaults`.
solvers::CvodeSettings readCvodesSettings(ConfigNode& table, solvers::CvodeSettings defaults);

/// The help lines of readCvodesSettings' keys, with these defaults.
std::string cvodesSettingsHelp(const solvers::CvodeSettings& defaults);

/// The structured QP's keys of a qLPV-NMPC type (qlpv_nmpc, rover_qlpv_nmpc): qp_solver =
/// "riccati" (the default) | "sparse_kkt" sets qp_solver; the table [controllers.qp]
/// (max_iterations, tol_stationarity, tol_primal, tol_complementarity, warm_start,
/// warm_start_push, try_unconstrained, try_active_set) sets qp, a key that is absent keeping its
/// value.
void readQpSettings(ConfigNode& table, solvers::QpSettings& qp,
                    solvers::LtvQpSolverFactory& qp_solver);

/// The help lines of readQpSettings' keys, with these defaults.
std::string qpSettingsHelp(const solvers::QpSettings& defaults);

}  // namespace octane::experiments
