#include "octane/experiments/records/dump.hpp"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <system_error>
#include <utility>

#include "octane/core/error.hpp"
#include "octane/experiments/harness/build_info.hpp"
#include "octane/experiments/harness/files.hpp"

namespace octane::experiments {
namespace {

using nlohmann::json;
using solvers::QpRowId;

// ---------------------------------------------------------------------------------------------
// Writing

json number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;  // nlohmann writes the shortest text that reads back to the same double
}

json matrixJson(const MatrixCRef& m) {
  json data = json::array();
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) data.push_back(number(m(i, j)));
  }
  return {{"rows", m.rows()}, {"cols", m.cols()}, {"data", std::move(data)}};
}

json vectorJson(const VectorCRef& v) {
  json data = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) data.push_back(number(v[i]));
  return data;
}

const char* kindName(QpRowId::Kind kind) {
  switch (kind) {
    case QpRowId::Kind::None:
      return "none";
    case QpRowId::Kind::InputBound:
      return "input_bound";
    case QpRowId::Kind::StateBound:
      return "state_bound";
    case QpRowId::Kind::General:
      return "general";
    case QpRowId::Kind::Equality:
      return "equality";
    case QpRowId::Kind::Dynamics:
      return "dynamics";
  }
  return "none";
}

json settingsJson(const solvers::QpSettings& s) {
  return {{"max_iterations", s.max_iterations},
          {"tol_stationarity", number(s.tol_stationarity)},
          {"tol_primal", number(s.tol_primal)},
          {"tol_complementarity", number(s.tol_complementarity)},
          {"tol_infeasibility", number(s.tol_infeasibility)},
          {"warm_start", s.warm_start},
          {"try_unconstrained", s.try_unconstrained},
          {"warm_start_push", number(s.warm_start_push)},
          {"initial_slack", number(s.initial_slack)},
          {"step_fraction", number(s.step_fraction)},
          {"kkt_regularization", number(s.kkt_regularization)},
          {"refinement_steps", s.refinement_steps}};
}

// ---------------------------------------------------------------------------------------------
// Reading: every access checked, every message "<source>: key '<path>': expected ..., got ...".

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& expected,
                         const json* got) const {
    std::string text = source_ + ": key '" + key + "': expected " + expected;
    if (got != nullptr) {
      std::string shown = got->dump();
      if (shown.size() > 40) shown = shown.substr(0, 37) + "...";
      text += ", got " + shown;
    } else {
      text += ", but it is missing";
    }
    throw Error(text);
  }

  const json& member(const json& object, const std::string& parent, const char* key) const {
    const std::string path = parent.empty() ? key : parent + "." + key;
    if (!object.is_object()) fail(parent.empty() ? "(document)" : parent, "a JSON object", &object);
    const auto it = object.find(key);
    if (it == object.end()) fail(path, "a value", nullptr);
    return *it;
  }

  double real(const json& v, const std::string& key) const {
    if (v.is_number()) return v.get<double>();
    if (v.is_string()) {
      const auto& s = v.get_ref<const std::string&>();
      if (s == "inf") return std::numeric_limits<double>::infinity();
      if (s == "-inf") return -std::numeric_limits<double>::infinity();
      if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    }
    fail(key, "a number or \"inf\", \"-inf\", \"nan\"", &v);
  }

  long long integer(const json& v, const std::string& key, long long lo, long long hi) const {
    if (!v.is_number_integer()) fail(key, "an integer", &v);
    const long long value = v.is_number_unsigned()
                                ? static_cast<long long>(std::min<std::uint64_t>(
                                      v.get<std::uint64_t>(), static_cast<std::uint64_t>(hi) + 1))
                                : v.get<long long>();
    if (value < lo || value > hi) {
      fail(key, "an integer in " + std::to_string(lo) + ".." + std::to_string(hi), &v);
    }
    return value;
  }

  bool boolean(const json& v, const std::string& key) const {
    if (!v.is_boolean()) fail(key, "true or false", &v);
    return v.get<bool>();
  }

  std::string text(const json& v, const std::string& key) const {
    if (!v.is_string()) fail(key, "a string", &v);
    return v.get<std::string>();
  }

  Matrix matrix(const json& v, const std::string& key, Eigen::Index rows, Eigen::Index cols) const {
    const Eigen::Index r = integer(member(v, key, "rows"), key + ".rows", 0, kMaxSize);
    const Eigen::Index c = integer(member(v, key, "cols"), key + ".cols", 0, kMaxSize);
    if (r != rows || c != cols) {
      fail(key, "a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix", &v);
    }
    const json& data = member(v, key, "data");
    if (!data.is_array() || static_cast<long long>(data.size()) != static_cast<long long>(r) * c) {
      fail(key + ".data",
           "an array of " + std::to_string(static_cast<long long>(r) * c) +
               " numbers (column-major)",
           &data);
    }
    Matrix m(r, c);
    for (Eigen::Index j = 0; j < c; ++j) {
      for (Eigen::Index i = 0; i < r; ++i) {
        const auto idx = static_cast<std::size_t>(j * r + i);
        m(i, j) = real(data[idx], key + ".data[" + std::to_string(idx) + "]");
      }
    }
    return m;
  }

  Vector vector(const json& v, const std::string& key, Eigen::Index n) const {
    if (!v.is_array() || static_cast<Eigen::Index>(v.size()) != n) {
      fail(key, "an array of " + std::to_string(n) + " numbers", &v);
    }
    Vector out(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      out[i] = real(v[static_cast<std::size_t>(i)], key + "[" + std::to_string(i) + "]");
    }
    return out;
  }

  std::vector<std::string> names(const json& v, const std::string& key, std::size_t n) const {
    if (!v.is_array() || (!v.empty() && v.size() != n)) {
      fail(key, "an array of " + std::to_string(n) + " strings (or an empty one)", &v);
    }
    std::vector<std::string> out;
    for (std::size_t i = 0; i < v.size(); ++i)
      out.push_back(text(v[i], key + "[" + std::to_string(i) + "]"));
    return out;
  }

  const std::string& source() const noexcept { return source_; }
  // Sizes above this are rejected before anything is allocated.
  static constexpr long long kMaxSize = 1'000'000;

 private:
  std::string source_;
};

SolveStatus statusFromName(const Reader& in, const json& v, const std::string& key) {
  const std::string name = in.text(v, key);
  for (SolveStatus s :
       {SolveStatus::Success, SolveStatus::MaxIterations, SolveStatus::Infeasible,
        SolveStatus::NumericalError, SolveStatus::InvalidInput, SolveStatus::Fallback}) {
    if (name == toString(s)) return s;
  }
  in.fail(key,
          "a solve status (success, max_iterations, infeasible, numerical_error, "
          "invalid_input, fallback)",
          &v);
}

QpRowId::Kind kindFromName(const Reader& in, const json& v, const std::string& key) {
  const std::string name = in.text(v, key);
  for (QpRowId::Kind k :
       {QpRowId::Kind::None, QpRowId::Kind::InputBound, QpRowId::Kind::StateBound,
        QpRowId::Kind::General, QpRowId::Kind::Equality, QpRowId::Kind::Dynamics}) {
    if (name == kindName(k)) return k;
  }
  in.fail(key, "a row kind (none, input_bound, state_bound, general, equality, dynamics)", &v);
}

solvers::QpSettings readSettings(const Reader& in, const json& s) {
  solvers::QpSettings out;
  const std::string p = "settings";
  auto real = [&](const char* key) { return in.real(in.member(s, p, key), p + "." + key); };
  out.max_iterations = static_cast<int>(
      in.integer(in.member(s, p, "max_iterations"), p + ".max_iterations", 1, 1'000'000));
  out.tol_stationarity = real("tol_stationarity");
  out.tol_primal = real("tol_primal");
  out.tol_complementarity = real("tol_complementarity");
  out.tol_infeasibility = real("tol_infeasibility");
  out.warm_start = in.boolean(in.member(s, p, "warm_start"), p + ".warm_start");
  out.try_unconstrained =
      in.boolean(in.member(s, p, "try_unconstrained"), p + ".try_unconstrained");
  out.warm_start_push = real("warm_start_push");
  out.initial_slack = real("initial_slack");
  out.step_fraction = real("step_fraction");
  out.kkt_regularization = real("kkt_regularization");
  out.refinement_steps = static_cast<int>(
      in.integer(in.member(s, p, "refinement_steps"), p + ".refinement_steps", 0, 1000));
  try {
    out.validate();
  } catch (const Error& e) {
    throw Error(in.source() + ": key 'settings': " + e.what());
  }
  return out;
}

// The head of every dump: format, version, controller, sample and time.
void readHead(const Reader& in, const json& doc, const char* format, int version,
              std::string& controller, int& sample, double& t) {
  const json& f = in.member(doc, "", "format");
  if (!f.is_string() || f.get<std::string>() != format) {
    in.fail("format", std::string("\"") + format + "\"", &f);
  }
  in.integer(in.member(doc, "", "version"), "version", version, version);
  controller = in.text(in.member(doc, "", "controller"), "controller");
  sample = static_cast<int>(
      in.integer(in.member(doc, "", "sample"), "sample", 0, std::numeric_limits<int>::max()));
  t = in.real(in.member(doc, "", "t"), "t");
}

}  // namespace

void DumpSettings::validate() const {
  if (every < 0) throw Error("dump every: expected an integer >= 0, got " + std::to_string(every));
  if (max_files < 0) {
    throw Error("dump max_files: expected an integer >= 0, got " + std::to_string(max_files));
  }
  for (int s : samples) {
    if (s < 0) throw Error("dump samples: expected sample numbers >= 0, got " + std::to_string(s));
  }
}

json qpDumpJson(const solvers::QpSolveRecord& record, const json& context) {
  if (record.qp == nullptr || record.settings == nullptr || record.result == nullptr) {
    throw Error("qpDumpJson: the record has no QP, settings or result");
  }
  const solvers::LtvQp& qp = *record.qp;
  const solvers::LtvQpDimensions& d = qp.dims();
  const solvers::QpResult& r = *record.result;
  json stages = json::array();
  for (int k = 0; k < d.N; ++k) {
    const solvers::LtvQpStage& s = qp.stage(k);
    stages.push_back(
        {{"A", matrixJson(s.A)},       {"B", matrixJson(s.B)},       {"c", vectorJson(s.c)},
         {"Q", matrixJson(s.Q)},       {"S", matrixJson(s.S)},       {"R", matrixJson(s.R)},
         {"q", vectorJson(s.q)},       {"r", vectorJson(s.r)},       {"Cz", matrixJson(s.Cz)},
         {"Dz", matrixJson(s.Dz)},     {"ez", vectorJson(s.ez)},     {"z_ref", vectorJson(s.z_ref)},
         {"W", matrixJson(s.W)},       {"u_lb", vectorJson(s.u_lb)}, {"u_ub", vectorJson(s.u_ub)},
         {"x_lb", vectorJson(s.x_lb)}, {"x_ub", vectorJson(s.x_ub)}, {"G", matrixJson(s.G)},
         {"H", matrixJson(s.H)},       {"d_lo", vectorJson(s.d_lo)}, {"d_hi", vectorJson(s.d_hi)},
         {"E", matrixJson(s.E)},       {"F", matrixJson(s.F)},       {"f", vectorJson(s.f)}});
  }
  const solvers::LtvQpTerminal& T = qp.terminal();
  json doc;
  doc["format"] = kQpDumpFormat;
  doc["version"] = kQpDumpVersion;
  doc["controller"] = std::string(record.controller);
  doc["sample"] = record.sample;
  doc["t"] = number(record.t);
  doc["qp_iteration"] = record.iteration;
  doc["warm_started"] = record.warm_started;
  doc["backend"] = std::string(record.backend);
  doc["build"] = environmentJson();
  doc["experiment"] = context;
  doc["settings"] = settingsJson(*record.settings);
  doc["dimensions"] = {{"N", d.N},
                       {"nx", d.nx},
                       {"nu", d.nu},
                       {"nz", d.nz},
                       {"ng", d.ng},
                       {"ne", d.ne},
                       {"ng_terminal", d.ng_terminal},
                       {"state_bounds", d.state_bounds}};
  doc["names"] = {{"states", qp.state_names},
                  {"inputs", qp.input_names},
                  {"rows", qp.row_names},
                  {"terminal_rows", qp.terminal_row_names},
                  {"equalities", qp.equality_names}};
  doc["x0"] = vectorJson(qp.x0());
  doc["stages"] = std::move(stages);
  doc["terminal"] = {{"Q", matrixJson(T.Q)},       {"q", vectorJson(T.q)},
                     {"x_lb", vectorJson(T.x_lb)}, {"x_ub", vectorJson(T.x_ub)},
                     {"G", matrixJson(T.G)},       {"d_lo", vectorJson(T.d_lo)},
                     {"d_hi", vectorJson(T.d_hi)}};
  doc["result"] = {{"status", std::string(toString(r.status))},
                   {"iterations", r.iterations},
                   {"objective", number(r.objective)},
                   {"primal_residual", number(r.primal_residual)},
                   {"stationarity_residual", number(r.stationarity_residual)},
                   {"duality_gap", number(r.duality_gap)},
                   {"x", matrixJson(r.x)},
                   {"u", matrixJson(r.u)},
                   {"infeasible_row",
                    {{"kind", kindName(r.infeasible_row.kind)},
                     {"stage", r.infeasible_row.stage},
                     {"index", r.infeasible_row.index},
                     {"upper", r.infeasible_row.upper}}},
                   {"detail", std::string(record.detail)}};
  return doc;
}

QpDump readQpDump(const json& doc, const std::string& source) {
  const Reader in(source);
  QpDump out;
  readHead(in, doc, kQpDumpFormat, kQpDumpVersion, out.controller, out.sample, out.t);
  out.qp_iteration = static_cast<int>(
      in.integer(in.member(doc, "", "qp_iteration"), "qp_iteration", 0, 1'000'000));
  out.warm_started = in.boolean(in.member(doc, "", "warm_started"), "warm_started");
  out.backend = in.text(in.member(doc, "", "backend"), "backend");
  out.build = doc.contains("build") ? doc["build"] : json::object();
  out.experiment = doc.contains("experiment") ? doc["experiment"] : json::object();
  out.settings = readSettings(in, in.member(doc, "", "settings"));

  // Dimensions first, every matrix checked against them and read into the stage data before the
  // QP is sized: what is allocated is bounded by what the file holds.
  const json& dj = in.member(doc, "", "dimensions");
  auto dim = [&](const char* key, long long lo) {
    return static_cast<int>(in.integer(in.member(dj, "dimensions", key),
                                       std::string("dimensions.") + key, lo, Reader::kMaxSize));
  };
  solvers::LtvQpDimensions d;
  d.N = dim("N", 1);
  d.nx = dim("nx", 1);
  d.nu = dim("nu", 1);
  d.nz = dim("nz", 0);
  d.ng = dim("ng", 0);
  d.ne = dim("ne", 0);
  d.ng_terminal = dim("ng_terminal", 0);
  d.state_bounds =
      in.boolean(in.member(dj, "dimensions", "state_bounds"), "dimensions.state_bounds");
  try {
    d.validate();
  } catch (const Error& e) {
    throw Error(source + ": key 'dimensions': " + e.what());
  }
  const json& sj = in.member(doc, "", "stages");
  if (!sj.is_array() || static_cast<long long>(sj.size()) != d.N) {
    in.fail("stages", "an array of N = " + std::to_string(d.N) + " stages", &sj);
  }
  const int nx = d.nx, nu = d.nu, nz = d.nz, ng = d.ng, ne = d.ne;
  const int nxb = d.state_bounds ? nx : 0;
  std::vector<solvers::LtvQpStage> stages(static_cast<std::size_t>(d.N));
  for (int k = 0; k < d.N; ++k) {
    const json& s = sj[static_cast<std::size_t>(k)];
    const std::string p = "stages[" + std::to_string(k) + "]";
    auto M = [&](const char* key, int rows, int cols) {
      return in.matrix(in.member(s, p, key), p + "." + key, rows, cols);
    };
    auto V = [&](const char* key, int n) {
      return in.vector(in.member(s, p, key), p + "." + key, n);
    };
    solvers::LtvQpStage& st = stages[static_cast<std::size_t>(k)];
    st.A = M("A", nx, nx);
    st.B = M("B", nx, nu);
    st.c = V("c", nx);
    st.Q = M("Q", nx, nx);
    st.S = M("S", nu, nx);
    st.R = M("R", nu, nu);
    st.q = V("q", nx);
    st.r = V("r", nu);
    st.Cz = M("Cz", nz, nx);
    st.Dz = M("Dz", nz, nu);
    st.ez = V("ez", nz);
    st.z_ref = V("z_ref", nz);
    st.W = M("W", nz, nz);
    st.u_lb = V("u_lb", nu);
    st.u_ub = V("u_ub", nu);
    st.x_lb = V("x_lb", nxb);
    st.x_ub = V("x_ub", nxb);
    st.G = M("G", ng, nx);
    st.H = M("H", ng, nu);
    st.d_lo = V("d_lo", ng);
    st.d_hi = V("d_hi", ng);
    st.E = M("E", ne, nx);
    st.F = M("F", ne, nu);
    st.f = V("f", ne);
  }
  const json& tj = in.member(doc, "", "terminal");
  solvers::LtvQpTerminal terminal;
  terminal.Q = in.matrix(in.member(tj, "terminal", "Q"), "terminal.Q", nx, nx);
  terminal.q = in.vector(in.member(tj, "terminal", "q"), "terminal.q", nx);
  terminal.x_lb = in.vector(in.member(tj, "terminal", "x_lb"), "terminal.x_lb", nxb);
  terminal.x_ub = in.vector(in.member(tj, "terminal", "x_ub"), "terminal.x_ub", nxb);
  terminal.G = in.matrix(in.member(tj, "terminal", "G"), "terminal.G", d.ng_terminal, nx);
  terminal.d_lo = in.vector(in.member(tj, "terminal", "d_lo"), "terminal.d_lo", d.ng_terminal);
  terminal.d_hi = in.vector(in.member(tj, "terminal", "d_hi"), "terminal.d_hi", d.ng_terminal);
  const Vector x0 = in.vector(in.member(doc, "", "x0"), "x0", nx);

  const json& nj = in.member(doc, "", "names");
  out.qp = solvers::LtvQp(d);
  out.qp.state_names =
      in.names(in.member(nj, "names", "states"), "names.states", static_cast<std::size_t>(nx));
  out.qp.input_names =
      in.names(in.member(nj, "names", "inputs"), "names.inputs", static_cast<std::size_t>(nu));
  out.qp.row_names =
      in.names(in.member(nj, "names", "rows"), "names.rows", static_cast<std::size_t>(ng));
  out.qp.terminal_row_names =
      in.names(in.member(nj, "names", "terminal_rows"), "names.terminal_rows",
               static_cast<std::size_t>(d.ng_terminal));
  out.qp.equality_names = in.names(in.member(nj, "names", "equalities"), "names.equalities",
                                   static_cast<std::size_t>(ne));
  for (int k = 0; k < d.N; ++k) out.qp.stage(k) = std::move(stages[static_cast<std::size_t>(k)]);
  out.qp.terminal() = std::move(terminal);
  out.qp.x0() = x0;
  try {
    out.qp.validate();
  } catch (const Error& e) {
    throw Error(source + ": " + e.what());
  }

  const json& rj = in.member(doc, "", "result");
  out.status = statusFromName(in, in.member(rj, "result", "status"), "result.status");
  out.iterations = static_cast<int>(
      in.integer(in.member(rj, "result", "iterations"), "result.iterations", 0, 100'000'000));
  out.objective = in.real(in.member(rj, "result", "objective"), "result.objective");
  out.primal_residual =
      in.real(in.member(rj, "result", "primal_residual"), "result.primal_residual");
  out.stationarity_residual =
      in.real(in.member(rj, "result", "stationarity_residual"), "result.stationarity_residual");
  out.duality_gap = in.real(in.member(rj, "result", "duality_gap"), "result.duality_gap");
  out.x = in.matrix(in.member(rj, "result", "x"), "result.x", nx, d.N + 1);
  out.u = in.matrix(in.member(rj, "result", "u"), "result.u", nu, d.N);
  const json& ij = in.member(rj, "result", "infeasible_row");
  out.infeasible_row.kind = kindFromName(in, in.member(ij, "result.infeasible_row", "kind"),
                                         "result.infeasible_row.kind");
  out.infeasible_row.stage = static_cast<int>(in.integer(
      in.member(ij, "result.infeasible_row", "stage"), "result.infeasible_row.stage", -1, d.N));
  out.infeasible_row.index =
      static_cast<int>(in.integer(in.member(ij, "result.infeasible_row", "index"),
                                  "result.infeasible_row.index", -1, Reader::kMaxSize));
  out.infeasible_row.upper =
      in.boolean(in.member(ij, "result.infeasible_row", "upper"), "result.infeasible_row.upper");
  out.detail = in.text(in.member(rj, "result", "detail"), "result.detail");
  return out;
}

json nlpDumpJson(const NlpSolveRecord& record, const json& context) {
  const NlpProblem& p = record.problem;
  const NlpResult& r = record.result;
  json doc;
  doc["format"] = kNlpDumpFormat;
  doc["version"] = kNlpDumpVersion;
  doc["controller"] = std::string(record.controller);
  doc["sample"] = record.sample;
  doc["t"] = number(record.t);
  doc["solver"] = std::string(record.solver);
  doc["warm"] = record.warm;
  doc["build"] = environmentJson();
  doc["experiment"] = context;
  doc["dimensions"] = {{"n", p.n()},
                       {"m", p.m()},
                       {"nx", record.state.size()},
                       {"nu", record.u_ref.rows()},
                       {"N", record.u_ref.cols()}};
  doc["state"] = vectorJson(record.state);
  doc["x_ref"] = matrixJson(record.x_ref);
  doc["u_ref"] = matrixJson(record.u_ref);
  doc["start"] = {{"x", vectorJson(record.initial_guess)},
                  {"lambda", vectorJson(record.lambda0)},
                  {"z_lower", vectorJson(record.z_lower0)},
                  {"z_upper", vectorJson(record.z_upper0)}};
  doc["bounds"] = {{"x_lower", vectorJson(p.variableLower())},
                   {"x_upper", vectorJson(p.variableUpper())},
                   {"g_lower", vectorJson(p.constraintLower())},
                   {"g_upper", vectorJson(p.constraintUpper())}};
  doc["result"] = {{"status", std::string(toString(r.status))},
                   {"solver_status", r.solver_status},
                   {"iterations", r.iterations},
                   {"objective", number(r.objective)},
                   {"constraint_violation", number(r.constraint_violation)},
                   {"worst_violation", r.worst_violation},
                   {"x", vectorJson(r.x)}};
  return doc;
}

NlpDump readNlpDump(const json& doc, const std::string& source) {
  const Reader in(source);
  NlpDump out;
  readHead(in, doc, kNlpDumpFormat, kNlpDumpVersion, out.controller, out.sample, out.t);
  out.solver = in.text(in.member(doc, "", "solver"), "solver");
  out.input.t = out.t;
  out.input.warm = in.boolean(in.member(doc, "", "warm"), "warm");
  out.build = doc.contains("build") ? doc["build"] : json::object();
  out.experiment = in.member(doc, "", "experiment");
  if (!out.experiment.is_object()) in.fail("experiment", "a JSON object", &out.experiment);

  const json& dj = in.member(doc, "", "dimensions");
  auto dim = [&](const char* key, long long lo) {
    return static_cast<int>(in.integer(in.member(dj, "dimensions", key),
                                       std::string("dimensions.") + key, lo, Reader::kMaxSize));
  };
  out.n = dim("n", 1);
  out.m = dim("m", 0);
  const int nx = dim("nx", 1), nu = dim("nu", 1), N = dim("N", 1);
  if (static_cast<long long>(nx) * (N + 1) > Reader::kMaxSize ||
      static_cast<long long>(nu) * N > Reader::kMaxSize) {
    in.fail("dimensions", "nx * (N + 1) and nu * N of at most " + std::to_string(Reader::kMaxSize),
            &dj);
  }
  out.input.state = in.vector(in.member(doc, "", "state"), "state", nx);
  out.input.x_ref = in.matrix(in.member(doc, "", "x_ref"), "x_ref", nx, N + 1);
  out.input.u_ref = in.matrix(in.member(doc, "", "u_ref"), "u_ref", nu, N);
  const json& sj = in.member(doc, "", "start");
  out.input.initial_guess = in.vector(in.member(sj, "start", "x"), "start.x", out.n);
  out.input.lambda0 = in.vector(in.member(sj, "start", "lambda"), "start.lambda", out.m);
  out.input.z_lower0 = in.vector(in.member(sj, "start", "z_lower"), "start.z_lower", out.n);
  out.input.z_upper0 = in.vector(in.member(sj, "start", "z_upper"), "start.z_upper", out.n);
  const json& bj = in.member(doc, "", "bounds");
  out.x_lower = in.vector(in.member(bj, "bounds", "x_lower"), "bounds.x_lower", out.n);
  out.x_upper = in.vector(in.member(bj, "bounds", "x_upper"), "bounds.x_upper", out.n);
  out.g_lower = in.vector(in.member(bj, "bounds", "g_lower"), "bounds.g_lower", out.m);
  out.g_upper = in.vector(in.member(bj, "bounds", "g_upper"), "bounds.g_upper", out.m);
  const json& rj = in.member(doc, "", "result");
  out.status = statusFromName(in, in.member(rj, "result", "status"), "result.status");
  out.solver_status = in.text(in.member(rj, "result", "solver_status"), "result.solver_status");
  out.iterations = static_cast<int>(
      in.integer(in.member(rj, "result", "iterations"), "result.iterations", 0, 100'000'000));
  out.objective = in.real(in.member(rj, "result", "objective"), "result.objective");
  out.constraint_violation =
      in.real(in.member(rj, "result", "constraint_violation"), "result.constraint_violation");
  out.worst_violation =
      in.text(in.member(rj, "result", "worst_violation"), "result.worst_violation");
  out.x = in.vector(in.member(rj, "result", "x"), "result.x", out.n);
  return out;
}

json readDumpDocument(const std::filesystem::path& path, std::string& format) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw Error(path.string() + ": cannot be opened");
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    throw Error(path.string() + ": not a JSON document (" + e.what() + ")");
  }
  const Reader in(path.string());
  const json& f = in.member(doc, "", "format");
  if (f.is_string() &&
      (f.get<std::string>() == kQpDumpFormat || f.get<std::string>() == kNlpDumpFormat)) {
    format = f.get<std::string>();
    return doc;
  }
  in.fail("format", std::string("\"") + kQpDumpFormat + "\" or \"" + kNlpDumpFormat + "\"", &f);
}

QpDump readQpDump(const std::string& text, const std::string& source) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    throw Error(source + ": not a JSON document (" + e.what() + ")");
  }
  return readQpDump(doc, source);
}

QpDump readQpDumpFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot be opened");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return readQpDump(text, path.string());
}

DumpWriter::DumpWriter(std::filesystem::path directory, DumpSettings settings, json context)
    : directory_(std::move(directory)),
      settings_(std::move(settings)),
      context_(std::move(context)) {
  settings_.validate();
}

bool DumpWriter::wantsSample(int sample) const noexcept {
  if (settings_.every > 0 && sample % settings_.every == 0) return true;
  for (int s : settings_.samples) {
    if (s == sample) return true;
  }
  return false;
}

void DumpWriter::onQpSolve(const solvers::QpSolveRecord& record) {
  const bool failed = record.result != nullptr && record.result->status != SolveStatus::Success;
  write(record.sample, failed, [&] { return qpDumpJson(record, context_).dump() + "\n"; });
}

void DumpWriter::onNlpSolve(const NlpSolveRecord& record) {
  const bool failed = record.result.status != SolveStatus::Success;
  write(record.sample, failed, [&] { return nlpDumpJson(record, context_).dump() + "\n"; });
}

void DumpWriter::write(int sample, bool failed, const std::function<std::string()>& document) {
  if (failed && !settings_.failures && !wantsSample(sample)) return;
  if (static_cast<int>(files_.size()) >= settings_.max_files) {
    ++skipped_;
    return;
  }
  // A dump that cannot be written must not end the run it documents: the error is kept for
  // metadata.json and the loop goes on.
  try {
    std::error_code ec;
    std::filesystem::create_directories(directory_, ec);
    if (ec) {
      throw Error("dump folder '" + directory_.string() + "': cannot be created (" + ec.message() +
                  ")");
    }
    std::ostringstream name;
    name << "sample_" << sample << ".json";
    const std::filesystem::path path = directory_ / name.str();
    writeFileAtomically(path, document());
    files_.push_back(path);
  } catch (const std::exception& e) {
    ++skipped_;
    if (error_.empty()) error_ = e.what();
  }
}

}  // namespace octane::experiments
