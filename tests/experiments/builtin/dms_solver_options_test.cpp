// The dms controller type's solver pass-through: [controllers.X.ipopt] takes any Ipopt option
// by its name and type, [controllers.X.nlopt] any NLopt algorithm and stopping rule, and every
// unknown name or wrong type is an error naming the file, the key and what was expected.
#include <gtest/gtest.h>

#include <string>

#include "config_files.hpp"
#include "octane/experiments/builtin/builtin_types.hpp"
#include "octane/experiments/harness/experiment.hpp"
#include "octane/testing/error_message.hpp"

namespace octane::experiments {
namespace {

using test::replaced;
using test::TempDir;

constexpr const char* kDms = R"(
[experiment]
name = "dms_options"
duration = 0.1
dt = 0.05
x0 = [1.0, 0.0]

[model]
type = "double_integrator"

[[controllers]]
type = "dms"
name = "DMS"
horizon = 5
solver = "ipopt"
[controllers.weights]
q = [10.0, 1.0]
r = [0.01]
[controllers.ipopt]
mu_strategy = "adaptive"
bound_push = 1e-3
max_iter = 50
[controllers.nlopt]
algorithm = "LD_SLSQP"
ftol_abs = 1e-12
)";

TEST(DmsSolverOptions, IpoptAndNloptTablesPassThrough) {
  TempDir dir("dms_options");
  for (const char* solver : {"ipopt", "nlopt"}) {
    const std::string text =
        replaced(kDms, "solver = \"ipopt\"", std::string("solver = \"") + solver + "\"");
    Experiment e = loadExperiment(dir.write("dms.toml", text), builtinRegistry());
    const ExperimentOutput out = runExperiment(e, dir.path() / "results");
    ASSERT_EQ(out.records.size(), 1u);
    EXPECT_LT(out.records[0].u(0, 0), 0.0) << solver;  // pushes back from x = 1
  }
}

TEST(DmsSolverOptions, UnknownOptionsAndWrongTypesAreNamed) {
  TempDir dir("dms_option_errors");
  auto error = [&](const std::string& text) {
    return testing::messageOf(
        [&] { loadExperiment(dir.write("bad.toml", text), builtinRegistry()); });
  };
  const std::string unknown =
      error(replaced(kDms, "max_iter = 50", "max_iter = 50\ntol_typo = 1e-9"));
  EXPECT_NE(unknown.find("unknown key 'controllers[0].ipopt.tol_typo'"), std::string::npos)
      << unknown;
  EXPECT_NE(unknown.find("Ipopt has no option of that name"), std::string::npos) << unknown;
  const std::string type = error(replaced(kDms, "max_iter = 50", "max_iter = \"many\""));
  EXPECT_NE(type.find("controllers[0].ipopt.max_iter"), std::string::npos) << type;
  const std::string value = error(replaced(kDms, "\"adaptive\"", "\"fancy\""));
  EXPECT_NE(value.find("'mu_strategy': Ipopt rejected the value \"fancy\""), std::string::npos)
      << value;
  EXPECT_NE(value.find("bad.toml"), std::string::npos) << value;
  const std::string algorithm = error(
      replaced(replaced(kDms, "solver = \"ipopt\"", "solver = \"nlopt\""), "LD_SLSQP", "LD_FAST"));
  EXPECT_NE(algorithm.find("NLopt has no algorithm 'LD_FAST'"), std::string::npos) << algorithm;
  const std::string file = error(replaced(kDms, "solver = \"ipopt\"",
                                          "solver = \"ipopt\"\nipopt_options_file = \"none.opt\""));
  EXPECT_NE(file.find("none.opt"), std::string::npos) << file;
}

}  // namespace
}  // namespace octane::experiments
