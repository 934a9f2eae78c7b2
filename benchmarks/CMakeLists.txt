# Google Benchmark binaries. Each one's smallest case also runs under CTest as a smoke test
# (label benchmark-smoke); results with the commands that produced them: RESULTS.md.
find_package(benchmark REQUIRED)

# LTV-MPC QP backends (solvers/qp, solvers/sparse), and Ipopt on the same QPs for its iteration count.
octane_add_benchmark(qp_benchmark SOURCES qp_benchmark.cpp LIBS octane_solvers octane_sparse octane_blas octane_ipopt
  SMOKE_FILTER "BM_RiccatiIpmSolve/5$")

# Model-independent parts of an OCA step: stage 1, OCA and OCA-box (formulations/allocation, stage1).
octane_add_benchmark(allocation_benchmark SOURCES allocation_bench.cpp LIBS octane_formulations octane_rover
  SMOKE_FILTER "BM_Oca$")
# Against MuJoCo (only where it was found: cmake/OctaneDependencies.cmake).
if(OCTANE_HAVE_MUJOCO)
  octane_add_benchmark(multibody_benchmark SOURCES multibody_benchmark.cpp
    LIBS octane_models octane_rover mujoco::mujoco SMOKE_FILTER BM_OctaneAllTerms)
endif()

# NLP by multiple shooting + Ipopt: time split of a solve, warm-started MPC vs cold (nlp_benchmark.cpp).
octane_add_benchmark(nlp_benchmark SOURCES nlp_benchmark.cpp
  LIBS octane_formulations octane_models octane_ipopt octane_sundials SMOKE_FILTER "BM_MpcWarm/20$")

# The exact-NMPC reference: warm DMS-Ipopt samples on the rover system with CVODES over the move,
# its end and the hold (recorded states), change by change, vs RK4 in the same run; and one
# interval's integration with sensitivities.
octane_add_benchmark(dms_rover_benchmark SOURCES dms_rover_benchmark.cpp
  LIBS octane_rover SMOKE_FILTER "BM_RoverInterval/6$")
target_compile_definitions(dms_rover_benchmark PRIVATE OCTANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# One plant step, CVODE vs RK4, with and without sensitivities (solvers/sundials, core/rk4).
octane_add_benchmark(sundials_integrator_benchmark SOURCES sundials_integrator.cpp
  LIBS octane_sundials SMOKE_FILTER "Oscillator/Rk4$")

# Closed-loop harness: runner overhead per 10 s run vs. a cart-pole LQR run on CVODE (experiments/harness).
octane_add_benchmark(harness_benchmark SOURCES harness_benchmark.cpp
  LIBS octane_experiments SMOKE_FILTER "BM_RunnerOverhead$")

# Exact quasi-LPV realisation of the rover system: evaluate and discretise vs forwardDynamics
# (experiments/rover/qlpv, docs/qlpv.md).
octane_add_benchmark(rover_qlpv_benchmark SOURCES rover_qlpv_benchmark.cpp
  LIBS octane_rover SMOKE_FILTER "BM_QlpvDiscretise/16/200$")

# One two-stage control step on the rover system (stage 1 + LS/OCA/OCA-box, model terms
# included) vs the model terms alone (experiments/rover, docs/two_stage.md).
octane_add_benchmark(two_stage_benchmark SOURCES two_stage_benchmark.cpp
  LIBS octane_rover SMOKE_FILTER "BM_OcaStep$")

# One qLPV-NMPC control step on the rover system at N = 20, converged and RTI, in closed loop on
# the paper scenario, vs the OCA-box step (formulations/qlpv_mpc through experiments/rover, docs/qlpv_mpc.md).
octane_add_benchmark(qlpv_mpc_benchmark SOURCES qlpv_mpc_benchmark.cpp
  LIBS octane_rover SMOKE_FILTER "BM_NmpcStep/5/1/")

# A robot from its URDF (the mini-SSRMS): forward dynamics and full derivatives against MuJoCo's
# mj_forward and mjd_transitionFD on the same file (models/urdf, docs/models.md).
if(OCTANE_HAVE_MUJOCO)
  octane_add_benchmark(urdf_benchmark SOURCES urdf_benchmark.cpp
    LIBS octane_urdf mujoco::mujoco SMOKE_FILTER "BM_UrdfForwardDynamics$")
  target_compile_definitions(urdf_benchmark PRIVATE OCTANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# Automatic derivatives vs hand-written ones: the cart-pole written once on a templated scalar
# against models/simple's CartPole (calc, calcDiff, a DMS-Ipopt solve) and an autodiff cost.
octane_add_benchmark(autodiff_benchmark SOURCES autodiff_benchmark.cpp
  LIBS octane_formulations octane_models octane_ipopt SMOKE_FILTER "BM_CartPoleCalcDiffAutoDiff$")

# Sweeps through the `octane` program: throughput on 1 and 2 worker processes, resuming a
# completed sweep, merging its points (experiments/harness/sweep_runner, docs/experiments.md).
octane_add_benchmark(sweep_benchmark SOURCES sweep_benchmark.cpp SMOKE_FILTER "BM_SweepMerge/10/")
add_dependencies(sweep_benchmark octane_cli)
target_compile_definitions(sweep_benchmark PRIVATE OCTANE_CLI="$<TARGET_FILE:octane_cli>")
