#include "octane/experiments/harness/config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <utility>

namespace octane::experiments {

namespace {

std::string typeName(const TomlValue& v) {
  switch (v.type()) {
    case toml::value_t::boolean:
      return "a boolean";
    case toml::value_t::integer:
      return "an integer";
    case toml::value_t::floating:
      return "a number";
    case toml::value_t::string:
      return "a string";
    case toml::value_t::array:
      return "an array";
    case toml::value_t::table:
      return "a table";
    case toml::value_t::empty:
      return "nothing";
    default:
      return "a date/time";
  }
}

std::string shortest(double x) {
  char buffer[40];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buffer, sizeof buffer, "%.*g", digits, x);
    if (std::strtod(buffer, nullptr) == x) break;
  }
  return buffer;
}

/// What a value is, for "expected ..., got <describe>".
std::string describe(const TomlValue& v) {
  if (v.is_floating()) return shortest(v.as_floating());
  if (v.is_integer()) return std::to_string(v.as_integer());
  if (v.is_string()) return "the string \"" + v.as_string().str + "\"";
  if (v.is_boolean()) return v.as_boolean() ? "true" : "false";
  return typeName(v);
}

}  // namespace

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) {
    if (!out.empty()) out += ", ";
    out += s;
  }
  return out;
}

TomlValue parseTomlFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw Error(path.string() + ": no such file (expected a TOML experiment file)");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw Error(path.string() + ": is a folder (expected a TOML experiment file)");
  }
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxTomlFileSize) {
    throw Error(path.string() + ": " + std::to_string(size) + " bytes, more than the " +
                std::to_string(kMaxTomlFileSize) + " bytes an experiment file may have");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot be opened for reading");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parseTomlText(text, path.string());
}

namespace {

// TOML files are UTF-8. Checked before parsing: toml11 (3.7) reads out of bounds when it reports
// invalid UTF-8 inside a literal string (found by fuzzing, tests/fuzz/corpus).
void requireUtf8(const std::string& text, const std::string& name) {
  int line = 1;
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    std::size_t n = 0;
    unsigned int min = 0;
    if (c < 0x80) {
      if (c == '\n') ++line;
      ++i;
      continue;
    }
    if ((c & 0xE0) == 0xC0) {
      n = 1;
      min = 0x80;
    } else if ((c & 0xF0) == 0xE0) {
      n = 2;
      min = 0x800;
    } else if ((c & 0xF8) == 0xF0) {
      n = 3;
      min = 0x10000;
    } else
      n = 0;
    bool ok = n > 0;
    unsigned int cp = n == 1 ? (c & 0x1Fu) : n == 2 ? (c & 0x0Fu) : (c & 0x07u);
    for (std::size_t k = 1; ok && k <= n; ++k) {
      if (i + k >= text.size()) {
        ok = false;
        break;
      }
      const auto d = static_cast<unsigned char>(text[i + k]);
      if ((d & 0xC0) != 0x80) ok = false;
      cp = (cp << 6) | (d & 0x3Fu);
    }
    if (!ok || cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) {
      throw Error(name + ":" + std::to_string(line) + ": not valid UTF-8 (byte " +
                  std::to_string(i + 1) + "); TOML files are UTF-8");
    }
    i += n + 1;
  }
}

// toml11 (3.7) parses recursively and spends time proportional to the length of a value's line
// on every value (it formats the line for messages it may not need), so deep nesting overflows
// the stack and long lines take quadratic time. One linear pass refuses both before it parses.
void requireParsable(const std::string& text, const std::string& name) {
  const auto fail = [&](int line, const std::string& what) {
    throw Error(name + ":" + std::to_string(line) + ": " + what);
  };
  int line = 1;
  std::size_t line_start = 0;
  std::size_t values = 0;
  std::vector<char> open;  // '[' or '{' of the values around the position
  bool key = true;         // reading a key (line start, after '{' or ',' in an inline table)
  std::size_t dots = 0;    // dots of the key being read
  const auto too_long = [&] {
    fail(line, "line longer than " + std::to_string(kMaxTomlLineLength) +
                   " bytes (the limit of experiment files)");
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (i - line_start > kMaxTomlLineLength) too_long();
    if (c == '\n') {
      ++line;
      line_start = i + 1;
      if (open.empty()) {
        key = true;
        dots = 0;
      }
      continue;
    }
    if (c == '#') {
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
      continue;
    }
    if (c == '"' || c == '\'') {
      const bool multi = text.compare(i, 3, std::string(3, c)) == 0;
      i += multi ? 3 : 1;
      for (; i < text.size(); ++i) {
        if (c == '"' && text[i] == '\\') {
          ++i;
        } else if (text[i] == c && (!multi || text.compare(i, 3, std::string(3, c)) == 0)) {
          if (multi) i += 2;
          break;
        } else if (text[i] == '\n') {
          if (!multi) {  // toml11 reports the unterminated string; the line ends here
            --i;
            break;
          }
          ++line;
          line_start = i + 1;
        }
      }
      continue;
    }
    std::size_t depth = open.size();
    if (c == '.' && key) {
      ++dots;
    } else if (c == '=') {
      key = false;
      ++values;
    } else if (c == '[' || c == '{') {
      ++values;
      open.push_back(c);
      ++depth;
      key = key || c == '{';  // a table header [a.b] or [[a.b]] has a dotted key
      dots = 0;
    } else if (c == ']' || c == '}') {
      if (!open.empty()) open.pop_back();
      key = false;
    } else if (c == ',') {
      ++values;
      key = !open.empty() && open.back() == '{';
      dots = 0;
    }
    if (depth + dots > kMaxTomlDepth) {
      fail(line, "nested more than " + std::to_string(kMaxTomlDepth) +
                     " levels deep (arrays, inline tables and dotted keys; the limit of "
                     "experiment files)");
    }
    if (values > kMaxTomlValues) {
      fail(line, "more than " + std::to_string(kMaxTomlValues) +
                     " values (array entries, tables and key = value pairs; the limit of "
                     "experiment files)");
    }
  }
  if (text.size() - line_start > kMaxTomlLineLength) too_long();
}

}  // namespace

bool isValidUtf8(const std::string& text) {
  try {
    requireUtf8(text, "");
  } catch (const Error&) {
    return false;
  }
  return true;
}

TomlValue parseTomlText(const std::string& text, const std::string& name) {
  if (text.size() > kMaxTomlFileSize) {
    throw Error(name + ": " + std::to_string(text.size()) + " bytes, more than the " +
                std::to_string(kMaxTomlFileSize) + " bytes an experiment file may have");
  }
  requireUtf8(text, name);
  requireParsable(text, name);
  std::istringstream in(text);
  try {
    return toml::parse<toml::discard_comments, std::map, std::vector>(in, name);
  } catch (const toml::exception& e) {
    throw Error(name + ": TOML syntax error: " + e.what());
  }
}

std::string tomlText(const TomlValue& value) {
  return toml::format(value, 100, std::numeric_limits<double>::max_digits10);
}

nlohmann::json tomlToJson(const TomlValue& v) {
  switch (v.type()) {
    case toml::value_t::boolean:
      return v.as_boolean();
    case toml::value_t::integer:
      return v.as_integer();
    case toml::value_t::floating:
      return v.as_floating();
    case toml::value_t::string:
      return v.as_string().str;
    case toml::value_t::array: {
      nlohmann::json a = nlohmann::json::array();
      for (const auto& e : v.as_array()) a.push_back(tomlToJson(e));
      return a;
    }
    case toml::value_t::table: {
      nlohmann::json o = nlohmann::json::object();
      for (const auto& [k, e] : v.as_table()) o[k] = tomlToJson(e);
      return o;
    }
    case toml::value_t::empty:
      return nullptr;
    default: {
      std::ostringstream os;
      os << v;
      return os.str();
    }
  }
}

const TomlValue& ConfigNode::emptyTable() {
  static const TomlValue empty = TomlValue::table_type{};
  return empty;
}

ConfigNode::ConfigNode(const TomlValue& table, std::string file, std::string path)
    : table_(&table), file_(std::move(file)), path_(std::move(path)) {}

std::string ConfigNode::keyPath(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

std::string ConfigNode::where(const TomlValue* v) const {
  const TomlValue* at = v != nullptr ? v : table_;
  const auto line = at->location().line();
  // toml11 reports line 0 (or an unknown file) for values it did not read from the file.
  if (line == 0 || at->location().file_name() == "unknown file") return file_ + ": ";
  return file_ + ":" + std::to_string(line) + ": ";
}

Error ConfigNode::error(const std::string& key, const std::string& message) const {
  const TomlValue* v = nullptr;
  if (table_->is_table()) {
    const auto& t = table_->as_table();
    const auto it = t.find(key);
    if (it != t.end()) v = &it->second;
  }
  return Error(where(v) + "key '" + keyPath(key) + "': " + message);
}

bool ConfigNode::has(const std::string& key) const {
  return table_->is_table() && table_->as_table().count(key) > 0;
}

const TomlValue* ConfigNode::find(const std::string& key) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.push_back(key);
  if (!table_->is_table()) return nullptr;
  const auto& t = table_->as_table();
  const auto it = t.find(key);
  return it == t.end() ? nullptr : &it->second;
}

const TomlValue& ConfigNode::require(const std::string& key, const char* expected) {
  const TomlValue* v = find(key);
  if (v == nullptr) {
    throw Error(where(nullptr) + "missing key '" + keyPath(key) + "' (expected " + expected + ")");
  }
  return *v;
}

void ConfigNode::wrongType(const std::string& key, const TomlValue& v, const char* expected) const {
  throw Error(where(&v) + "key '" + keyPath(key) + "': expected " + expected + ", got " +
              describe(v));
}

double ConfigNode::number(const std::string& key) {
  const TomlValue& v = require(key, "a number");
  if (v.is_integer()) return static_cast<double>(v.as_integer());
  if (!v.is_floating()) wrongType(key, v, "a number");
  if (!std::isfinite(v.as_floating())) wrongType(key, v, "a finite number");
  return v.as_floating();
}

double ConfigNode::number(const std::string& key, double fallback) {
  return find(key) == nullptr ? fallback : number(key);
}

double ConfigNode::positiveNumber(const std::string& key) {
  const double x = number(key);
  if (!(x > 0.0)) wrongType(key, *find(key), "a positive number");
  return x;
}

double ConfigNode::positiveNumber(const std::string& key, double fallback) {
  return find(key) == nullptr ? fallback : positiveNumber(key);
}

double ConfigNode::nonNegativeNumber(const std::string& key, double fallback) {
  if (find(key) == nullptr) return fallback;
  const double x = number(key);
  if (!(x >= 0.0)) wrongType(key, *find(key), "a number >= 0");
  return x;
}

long ConfigNode::integer(const std::string& key, long fallback) {
  const TomlValue* v = find(key);
  if (v == nullptr) return fallback;
  if (!v->is_integer()) wrongType(key, *v, "an integer");
  return static_cast<long>(v->as_integer());
}

long ConfigNode::integer(const std::string& key, long fallback, long min, long max) {
  const long n = integer(key, fallback);
  if ((n < min || n > max) && find(key) != nullptr) {
    throw error(key, "expected an integer from " + std::to_string(min) + " to " +
                         std::to_string(max) + ", got " + std::to_string(n));
  }
  return n;
}

int ConfigNode::positiveInteger(const std::string& key, int fallback) {
  const long n = integer(key, fallback);
  if (n < 1) wrongType(key, *find(key), "a positive integer");
  if (n > std::numeric_limits<int>::max()) {
    throw error(key, "expected a positive integer of at most " +
                         std::to_string(std::numeric_limits<int>::max()) + ", got " +
                         std::to_string(n));
  }
  return static_cast<int>(n);
}

bool ConfigNode::boolean(const std::string& key, bool fallback) {
  const TomlValue* v = find(key);
  if (v == nullptr) return fallback;
  if (!v->is_boolean()) wrongType(key, *v, "a boolean (true or false)");
  return v->as_boolean();
}

std::string ConfigNode::string(const std::string& key) {
  const TomlValue& v = require(key, "a string");
  if (!v.is_string()) wrongType(key, v, "a string");
  if (v.as_string().str.empty()) wrongType(key, v, "a non-empty string");
  return v.as_string().str;
}

std::string ConfigNode::string(const std::string& key, const std::string& fallback) {
  return find(key) == nullptr ? fallback : string(key);
}

std::string ConfigNode::choice(const std::string& key, const std::vector<std::string>& choices,
                               const std::string& fallback) {
  const std::string s = string(key, fallback);
  if (std::find(choices.begin(), choices.end(), s) == choices.end()) {
    throw error(key, "expected one of: " + joined(choices) + "; got \"" + s + "\"");
  }
  return s;
}

Vector ConfigNode::numbers(const std::string& key, int size, bool allow_infinite) {
  const std::string expected = size >= 0 ? "an array of " + std::to_string(size) + " numbers"
                                         : std::string("an array of numbers");
  const TomlValue& v = require(key, expected.c_str());
  if (!v.is_array()) wrongType(key, v, expected.c_str());
  const auto& a = v.as_array();
  if (size >= 0 && static_cast<int>(a.size()) != size) {
    throw error(key, "expected " + expected + ", got " + std::to_string(a.size()));
  }
  Vector out(static_cast<Eigen::Index>(a.size()));
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto& e = a[i];
    double x = 0.0;
    if (e.is_integer()) {
      x = static_cast<double>(e.as_integer());
    } else if (e.is_floating()) {
      x = e.as_floating();
    } else {
      throw error(
          key, "expected " + expected + ", but entry " + std::to_string(i) + " is " + describe(e));
    }
    if (std::isnan(x) || (!allow_infinite && !std::isfinite(x))) {
      throw error(key,
                  "entry " + std::to_string(i) + (allow_infinite ? " is NaN" : " is not finite"));
    }
    out[static_cast<Eigen::Index>(i)] = x;
  }
  return out;
}

Matrix ConfigNode::columns(const std::string& key, int size) {
  const std::string expected =
      "an array of arrays of " + std::to_string(size) + " numbers (one array per entry)";
  const TomlValue& v = require(key, expected.c_str());
  if (!v.is_array()) wrongType(key, v, expected.c_str());
  const auto& a = v.as_array();
  if (a.empty()) throw error(key, "expected " + expected + ", got an empty array");
  Matrix out(size, static_cast<Eigen::Index>(a.size()));
  for (std::size_t j = 0; j < a.size(); ++j) {
    const std::string entry = "entry " + std::to_string(j);
    if (!a[j].is_array())
      throw error(key, "expected " + expected + ", but " + entry + " is " + describe(a[j]));
    const auto& row = a[j].as_array();
    if (static_cast<int>(row.size()) != size) {
      throw error(key, entry + ": expected " + std::to_string(size) + " numbers, got " +
                           std::to_string(row.size()));
    }
    for (std::size_t i = 0; i < row.size(); ++i) {
      const auto& e = row[i];
      double x = 0.0;
      if (e.is_integer()) {
        x = static_cast<double>(e.as_integer());
      } else if (e.is_floating()) {
        x = e.as_floating();
      } else {
        throw error(key, entry + ": expected numbers, but number " + std::to_string(i) + " is " +
                             describe(e));
      }
      if (!std::isfinite(x)) {
        throw error(key, entry + ": number " + std::to_string(i) + " is not finite");
      }
      out(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = x;
    }
  }
  return out;
}

Vector ConfigNode::vector(const std::string& key, int size) { return numbers(key, size, false); }

Vector ConfigNode::bounds(const std::string& key, int size) { return numbers(key, size, true); }

Vector ConfigNode::bounds(const std::string& key, int size, const Vector& fallback) {
  return find(key) == nullptr ? fallback : bounds(key, size);
}

Vector ConfigNode::vector(const std::string& key, int size, const Vector& fallback) {
  return find(key) == nullptr ? fallback : vector(key, size);
}

std::vector<std::string> ConfigNode::strings(const std::string& key,
                                             const std::vector<std::string>& fallback) {
  const TomlValue* v = find(key);
  if (v == nullptr) return fallback;
  if (!v->is_array()) wrongType(key, *v, "an array of strings");
  std::vector<std::string> out;
  for (const auto& e : v->as_array()) {
    if (!e.is_string()) {
      throw error(key, "expected an array of strings, but an entry is " + describe(e));
    }
    out.push_back(e.as_string().str);
  }
  return out;
}

ConfigNode ConfigNode::table(const std::string& key) {
  const TomlValue& v = require(key, "a table");
  if (!v.is_table()) wrongType(key, v, "a table");
  return ConfigNode(v, file_, keyPath(key));
}

ConfigNode ConfigNode::optionalTable(const std::string& key) {
  if (find(key) == nullptr) return ConfigNode(emptyTable(), file_, keyPath(key));
  return table(key);
}

std::vector<ConfigNode> ConfigNode::tables(const std::string& key) {
  const TomlValue& v = require(key, "an array of tables");
  if (!v.is_array() || v.as_array().empty()) wrongType(key, v, "a non-empty array of tables");
  std::vector<ConfigNode> out;
  const auto& a = v.as_array();
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::string path = keyPath(key) + "[" + std::to_string(i) + "]";
    if (!a[i].is_table()) {
      throw Error(where(&a[i]) + "key '" + path + "': expected a table, got " + describe(a[i]));
    }
    out.emplace_back(a[i], file_, path);
  }
  return out;
}

void ConfigNode::finish() const {
  if (!table_->is_table()) return;
  for (const auto& [key, value] : table_->as_table()) {
    if (std::find(known_.begin(), known_.end(), key) == known_.end()) {
      throw Error(where(&value) + "unknown key '" + keyPath(key) +
                  "' (expected one of: " + joined(known_) + ")");
    }
  }
}

}  // namespace octane::experiments
