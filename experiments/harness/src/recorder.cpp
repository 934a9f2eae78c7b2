#include "octane/experiments/harness/recorder.hpp"

#include <cstdio>
#include <fstream>
#include <system_error>

#include "octane/core/error.hpp"

namespace octane::experiments {

namespace {

void appendNumber(std::string& out, double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  out += buffer;
}

void prepareParent(const std::filesystem::path& path) {
  if (!path.has_parent_path()) return;
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  if (ec) {
    throw Error("cannot create folder '" + path.parent_path().string() + "': " + ec.message());
  }
}

}  // namespace

std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char ch : text) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

void writeTextFile(const std::filesystem::path& path, const std::string& text) {
  prepareParent(path);
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw Error("cannot open '" + path.string() + "' for writing");
  file.write(text.data(), static_cast<std::streamsize>(text.size()));
  file.close();
  if (!file) throw Error("cannot write '" + path.string() + "'");
}

void writeJsonFile(const std::filesystem::path& path, const nlohmann::json& json) {
  writeTextFile(path, json.dump(2) + "\n");
}

void writeTrajectoryCsv(const RunRecord& r, const std::filesystem::path& path) {
  const int nx = r.nx();
  const int nu = r.nu();
  const int n = r.steps();
  std::string out = "t";
  const auto column = [&out](const std::string& name, const char* suffix) {
    out += ',';
    out += csvField(name + suffix);
  };
  for (const auto& s : r.state_names) column(s, "");
  for (const auto& s : r.state_names) column(s, "_ref");
  for (const auto& s : r.input_names) column(s, "");
  for (const auto& s : r.input_names) column(s, "_ref");
  const bool applied = r.u_applied.rows() == nu && r.u_applied.cols() == n;
  if (applied) {
    for (const auto& s : r.input_names) column(s, "_applied");
  }
  out += ",status,iterations,residual,detail\n";
  for (int k = 0; k <= n; ++k) {
    appendNumber(out, r.t[k]);
    for (int i = 0; i < nx; ++i) {
      out += ',';
      appendNumber(out, r.x(i, k));
    }
    for (int i = 0; i < nx; ++i) {
      out += ',';
      appendNumber(out, r.x_ref(i, k));
    }
    if (k < n) {
      for (int i = 0; i < nu; ++i) {
        out += ',';
        appendNumber(out, r.u(i, k));
      }
      for (int i = 0; i < nu; ++i) {
        out += ',';
        appendNumber(out, r.u_ref(i, k));
      }
      for (int i = 0; applied && i < nu; ++i) {
        out += ',';
        appendNumber(out, r.u_applied(i, k));
      }
      const auto& s = r.stats[static_cast<std::size_t>(k)];
      out += ',';
      out += toString(s.status);
      out += ',';
      out += std::to_string(s.iterations);
      out += ',';
      appendNumber(out, s.residual);
      out += ',';
      if (!s.detailText().empty()) out += csvField(std::string(s.detailText()));
    } else {
      // No input is applied at the final sample.
      out += std::string(static_cast<std::size_t>((applied ? 3 : 2) * nu + 4), ',');
    }
    out += '\n';
  }
  writeTextFile(path, out);
}

void writeComputeTimesCsv(const RunRecord& r, const std::filesystem::path& path) {
  std::string out = "k,t,compute_time,model,derivatives,solver,integrator\n";
  for (int k = 0; k < r.steps(); ++k) {
    const auto& s = r.stats[static_cast<std::size_t>(k)];
    out += std::to_string(k);
    out += ',';
    appendNumber(out, r.t[k]);
    for (double v : {r.compute_time[k], s.timing.model, s.timing.derivatives, s.timing.solver,
                     s.timing.integrator}) {
      out += ',';
      appendNumber(out, v);
    }
    out += '\n';
  }
  writeTextFile(path, out);
}

}  // namespace octane::experiments
