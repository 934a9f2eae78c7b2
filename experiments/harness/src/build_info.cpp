#include "octane/experiments/harness/build_info.hpp"

#include <unistd.h>

#include <array>
#include <chrono>
#include <ctime>
#include <fstream>
#include <filesystem>
#include <system_error>
#include <thread>

#include "octane/experiments/build_info_config.hpp"
#include "octane/experiments/harness/plugin_loader.hpp"

namespace octane::experiments {

namespace {

std::string orUnknown(const char* s) {
  const std::string v(s);
  return v.empty() ? "unknown" : v;
}

}  // namespace

const BuildInfo& buildInfo() {
  static const BuildInfo info = [] {
    BuildInfo b;
    b.octane_version = OCTANE_BUILD_VERSION;
    b.git_revision = orUnknown(OCTANE_BUILD_GIT_REVISION);
    b.build_type = orUnknown(OCTANE_BUILD_TYPE);
    b.compiler = orUnknown(OCTANE_BUILD_COMPILER);
    b.libraries = {
        {"SUNDIALS", orUnknown(OCTANE_BUILD_SUNDIALS_VERSION)},
        {"Eigen", orUnknown(OCTANE_BUILD_EIGEN_VERSION)},
        {"Ipopt", orUnknown(OCTANE_BUILD_IPOPT_VERSION)},
        {"NLopt", orUnknown(OCTANE_BUILD_NLOPT_VERSION)},
        {"toml11", orUnknown(OCTANE_BUILD_TOML11_VERSION)},
        {"nlohmann_json", orUnknown(OCTANE_BUILD_NLOHMANN_JSON_VERSION)},
    };
    return b;
  }();
  return info;
}

MachineInfo machineInfo() {
  MachineInfo m;
  std::array<char, 256> host{};
  m.hostname = gethostname(host.data(), host.size() - 1) == 0 ? host.data() : "unknown";
  m.cpu_model = "unknown";
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) {
        m.cpu_model = line.substr(line.find_first_not_of(' ', colon + 1));
      }
      break;
    }
  }
  m.cores = static_cast<int>(std::thread::hardware_concurrency());
  return m;
}

std::string utcTimestamp() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::array<char, 32> buffer{};
  std::strftime(buffer.data(), buffer.size(), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buffer.data();
}

nlohmann::json environmentJson() {
  const BuildInfo& b = buildInfo();
  const MachineInfo m = machineInfo();
  nlohmann::json j;
  j["octane"] = {{"version", b.octane_version}, {"git_revision", b.git_revision}};
  j["build"] = {{"type", b.build_type}, {"compiler", b.compiler}};
  j["libraries"] = nlohmann::json::object();
  for (const auto& [name, version] : b.libraries) j["libraries"][name] = version;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  j["program"] = {{"path", ec ? std::string("unknown") : exe.string()},
                  {"sha256", programSha256()}};
  j["plugins"] = pluginsJson();
  j["machine"] = {{"hostname", m.hostname}, {"cpu_model", m.cpu_model}, {"cores", m.cores}};
  j["time"] = utcTimestamp();
  return j;
}

}  // namespace octane::experiments
