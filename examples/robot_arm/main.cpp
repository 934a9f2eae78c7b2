// COPS robot arm (minimum time t_f) by direct multiple shooting and Ipopt, at a sequence of grid
// sizes: prints the optimum against the published COPS 3.0 value and the relative error, which
// shrinks as N grows.
//
//   robot_arm [--intervals 50,100,200] [--integrator rk4|cvodes] [--substeps 1] [--rtol 1e-10]
#include "../common/convergence_study.hpp"

int main(int argc, char** argv) {
  return examples::runConvergenceStudy(argc, argv, "robot_arm",
                                       "COPS robot arm (minimum time t_f) by multiple shooting",
                                       [](int N) { return octane::models::robotArmProblem(N); });
}
