#pragma once
/// @file
/// Reading experiment files (TOML, parsed with toml11): a ConfigNode is one table of a file at a
/// dotted path ("controllers[1].weights"). Its getters check types and ranges and throw
/// octane::Error naming the file, the line, the full key and what was expected:
/// @code
///   cartpole_lqr.toml:4: key 'experiment.dt': expected a positive number, got -0.01
///   cartpole_lqr.toml:14: unknown key 'controllers[1].wieght' (expected one of: type, name, ...)
/// @endcode
/// Each getter records the key as known; finish() then rejects every key nobody asked for, so a
/// typo is never silently ignored. Factories of models and controllers (registry.hpp) read their
/// own tables through the same class.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <toml.hpp>

#include "octane/core/error.hpp"
#include "octane/core/types.hpp"

namespace octane::experiments {

/// toml11 value with ordered tables, so that messages and metadata are deterministic.
using TomlValue = toml::basic_value<toml::discard_comments, std::map, std::vector>;

/// Limits of an experiment file (docs/reliability.md), checked by one linear pass over the text
/// before toml11 parses it (toml11 recurses on nesting and spends time proportional to a line's
/// length on each of its values): larger files are refused with a message naming the file, the
/// line and the limit.
inline constexpr std::size_t kMaxTomlFileSize = 4u << 20;  ///< bytes
inline constexpr std::size_t kMaxTomlLineLength = 4096;    ///< bytes
inline constexpr std::size_t kMaxTomlDepth = 64;  ///< nested arrays, inline tables, dotted keys
inline constexpr std::size_t kMaxTomlValues = 100000;  ///< array entries, tables, key = value pairs

/// Parses a TOML file. Throws octane::Error for a missing or unreadable file or a syntax error
/// (the message starts with the file name).
TomlValue parseTomlFile(const std::filesystem::path& path);
/// The same from text; `name` stands for the file in messages.
TomlValue parseTomlText(const std::string& text, const std::string& name);

/// Whether `text` is valid UTF-8 (what TOML requires of a file, a key and a string): command-line
/// keys and values (--set, --zip) are checked with it before they enter an experiment.
bool isValidUtf8(const std::string& text);

/// The file as JSON (tables become objects, dates become strings), for run metadata.
nlohmann::json tomlToJson(const TomlValue& value);
/// The document written back as TOML text that parses to the same values (doubles to their
/// last digit), e.g. to embed an experiment in a problem dump.
std::string tomlText(const TomlValue& value);

/// The items separated by ", " (for messages listing the allowed names).
std::string joined(const std::vector<std::string>& items);

class ConfigNode {
 public:
  /// A view of `table` (which must outlive the node); `path` is its dotted key ("" for the root),
  /// `file` the name used in messages.
  ConfigNode(const TomlValue& table, std::string file, std::string path);

  const std::string& file() const noexcept { return file_; }
  const std::string& path() const noexcept { return path_; }
  /// The full dotted key of an entry of this table ("experiment.dt").
  std::string keyPath(const std::string& key) const;
  bool has(const std::string& key) const;

  double number(const std::string& key);  ///< required; integers are accepted
  double number(const std::string& key, double fallback);
  double positiveNumber(const std::string& key);  ///< > 0 and finite
  double positiveNumber(const std::string& key, double fallback);
  double nonNegativeNumber(const std::string& key, double fallback);
  long integer(const std::string& key, long fallback);
  /// An integer from `min` to `max` (a message naming the range otherwise).
  long integer(const std::string& key, long fallback, long min, long max);
  /// From 1 to INT_MAX: a larger file value is refused, never truncated into an int.
  int positiveInteger(const std::string& key, int fallback);
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key);  ///< required, non-empty
  std::string string(const std::string& key, const std::string& fallback);
  /// One of `choices`.
  std::string choice(const std::string& key, const std::vector<std::string>& choices,
                     const std::string& fallback);
  /// An array of finite numbers; `size` >= 0 requires that length.
  Vector vector(const std::string& key, int size = -1);
  Vector vector(const std::string& key, int size, const Vector& fallback);
  /// As vector(), with -inf and +inf allowed (TOML's -inf, inf): bounds and limits, where an
  /// infinite entry means "no bound".
  Vector bounds(const std::string& key, int size);
  Vector bounds(const std::string& key, int size, const Vector& fallback);
  /// An array of arrays of finite numbers ([[1.0, 2.0], [3.0, 4.0]]), one matrix column per
  /// inner array; every inner array must have `size` entries (size >= 0) and there must be at
  /// least one.
  Matrix columns(const std::string& key, int size);
  /// Strings of an array.
  std::vector<std::string> strings(const std::string& key,
                                   const std::vector<std::string>& fallback);
  /// A sub-table (required, or an empty table when optional and absent).
  ConfigNode table(const std::string& key);
  ConfigNode optionalTable(const std::string& key);
  /// An array of tables ([[controllers]]); element i has path "key[i]". Required and non-empty.
  std::vector<ConfigNode> tables(const std::string& key);

  /// Throws octane::Error for the first key of this table that no getter asked for.
  void finish() const;

  /// An octane::Error "<file>:<line>: key '<path.key>': <message>".
  Error error(const std::string& key, const std::string& message) const;

 private:
  const TomlValue* find(const std::string& key);
  Vector numbers(const std::string& key, int size, bool allow_infinite);
  const TomlValue& require(const std::string& key, const char* expected);
  [[noreturn]] void wrongType(const std::string& key, const TomlValue& v,
                              const char* expected) const;
  std::string where(const TomlValue* v) const;

  const TomlValue* table_;
  std::string file_;
  std::string path_;
  std::vector<std::string> known_;
  static const TomlValue& emptyTable();
};

}  // namespace octane::experiments
