#pragma once
/// @file
/// Keys of an experiment file set from the command line (`octane run --set KEY=VALUE`, and the
/// axes of `octane sweep --set KEY=V1,V2,...`): one parser of keys and values for both.

#include <string>
#include <vector>

#include "octane/experiments/harness/config.hpp"

namespace octane::experiments {

/// Sets `key` (dotted: "model.mass", "controllers[1].weights.q", "controllers[NMPC].horizon",
/// where [NAME] is the element of an array of tables whose `name` is NAME) in `root` to `value`,
/// creating missing tables on the way. Throws octane::Error "key '<key>': ..." when the path does
/// not fit the document (an index out of range, no element of that name, a value that is not a
/// table).
void setConfigValue(TomlValue& root, const std::string& key, const TomlValue& value);

/// Checks the syntax of a dotted key (setConfigValue's); throws its octane::Error.
void checkConfigKey(const std::string& key);

/// A value as written on the command line ("5", "1e-3", "[1, 2]", "true", "rti"): parsed as a
/// TOML value; text that is not one is taken as a string.
TomlValue parseCommandLineValue(const std::string& text);

/// Splits "V1,V2,[3, 4]" at the commas (or another `separator`) outside brackets, braces and
/// quotes.
std::vector<std::string> splitCommandLineList(const std::string& text, char separator = ',');

/// A --set argument split into its key and its values ("KEY=V" or "KEY=V1,V2,..."). Throws
/// octane::Error "--set <argument>: expected KEY=VALUE" when there is no key or no '='.
struct Override {
  std::string key;
  std::vector<std::string> values;  ///< as written, one per comma-separated value
};
Override parseOverride(const std::string& argument);

/// Applies single-value --set arguments to `root`. A multi-value one is an error here ("several
/// values make a sweep; run it with `octane sweep`"); every error starts with "--set <argument>".
void applyOverrides(TomlValue& root, const std::vector<std::string>& arguments);

}  // namespace octane::experiments
