#pragma once
// Writes experiment files into a fresh temporary folder for the harness and CLI tests.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

namespace octane::experiments::test {

/// A fresh folder under the system temp dir, removed on destruction.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    path_ =
        std::filesystem::temp_directory_path() /
        ("octane_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter()++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const auto p = path_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

 private:
  static int& counter() {
    static int c = 0;
    return c;
  }
  std::filesystem::path path_;
};

/// text with the first occurrence of `from` replaced by `to` (a test failure if there is none).
inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

inline std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// A small double-integrator experiment with two LQR weightings (1 s at dt = 0.01).
inline const char* kSmallConfig = R"(# small test experiment
[experiment]
name = "small"
duration = 1.0
dt = 0.01
x0 = [1.0, 0.0]

[model]
type = "double_integrator"
mass = 2.0

[[controllers]]
type = "lqr"
name = "LQR soft"
[controllers.weights]
q = [1.0, 0.1]
r = [1.0]

[[controllers]]
type = "lqr"
name = "LQR stiff"
weights = { q = [100.0, 1.0], r = [0.1] }
settings = { infinite_horizon = false, horizon = 200 }
)";

// kSmallConfig over 0.05 s with a third controller, "NMPC bound", that fails every sample: its
// state bound (position <= 0.5 from x0 = 1) is out of reach with its input limit, so every QP is
// infeasible and every input a fallback (a failed run: exit code 3).
inline std::string noSampleSucceedsConfig() {
  std::string text = replaced(kSmallConfig, "duration = 1.0", "duration = 0.05");
  text += R"(
[[controllers]]
type = "qlpv_nmpc"
name = "NMPC bound"
horizon = 5
[controllers.weights]
q = [1.0, 0.1]
r = [1.0]
[controllers.bounds]
state_upper = [0.5, inf]
input_lower = [-1.0]
input_upper = [1.0]
)";
  return text;
}

// A cart-pole 0.5 m off centre whose qLPV-NMPC must keep the cart within 0.1 m from the first
// predicted state on: every QP is infeasible, the controller falls back, and each failure is
// dumped (the first three, max_files = 3).
inline constexpr const char* kInfeasibleCartPoleConfig = R"(
[experiment]
name = "infeasible_cartpole"
duration = 0.25
dt = 0.05
x0 = [0.5, 0.1, 0.0, 0.0]

[model]
type = "cart_pole"
input_lower = [-5.0]
input_upper = [5.0]

[reference]
type = "constant"

[dump]
max_files = 3

[[controllers]]
type = "qlpv_nmpc"
name = "NMPC bound"
horizon = 8
[controllers.weights]
q = [10.0, 10.0, 1.0, 1.0]
r = [0.1]
[controllers.bounds]
state_lower = [-0.1, -inf, -inf, -inf]
state_upper = [0.1, inf, inf, inf]
)";

// Direct multiple shooting on the cart-pole with an iteration cap Ipopt cannot converge in: every
// sample ends in max_iterations (and is dumped); sample 2 would be dumped anyway.
inline constexpr const char* kCappedDmsCartPoleConfig = R"(
[experiment]
name = "capped_dms_cartpole"
duration = 0.2
dt = 0.05
x0 = [0.2, 0.3, 0.0, 0.0]

[model]
type = "cart_pole"
input_lower = [-20.0]
input_upper = [20.0]

[reference]
type = "constant"

[dump]
max_files = 4
samples = [3]

[[controllers]]
type = "dms"
name = "DMS capped"
horizon = 10
solver = "ipopt"
max_iterations = 2
[controllers.weights]
q = [10.0, 10.0, 1.0, 1.0]
r = [0.1]
)";

}  // namespace octane::experiments::test
