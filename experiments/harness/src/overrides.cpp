#include "octane/experiments/harness/overrides.hpp"

#include <algorithm>
#include <charconv>
#include <map>
#include <utility>

#include "octane/core/error.hpp"

namespace octane::experiments {

namespace {

struct Segment {
  std::string name;
  bool indexed = false;
  bool by_name = false;
  std::size_t index = 0;
  std::string element;  // [NAME]
};

std::vector<Segment> parseKey(const std::string& key) {
  if (!isValidUtf8(key)) throw Error("key is not valid UTF-8 (keys of experiment files are UTF-8)");
  auto bad = [&](const std::string& why) {
    return Error("key '" + key + "': " + why +
                 " (expected a dotted key such as model.mass, controllers[0].horizon or "
                 "controllers[NAME].horizon)");
  };
  std::vector<Segment> out;
  std::size_t i = 0;
  while (true) {
    Segment s;
    while (i < key.size() && key[i] != '.' && key[i] != '[') s.name += key[i++];
    if (s.name.empty()) throw bad("empty part");
    if (i < key.size() && key[i] == '[') {
      const std::size_t close = key.find(']', i);
      if (close == std::string::npos) throw bad("missing ']'");
      const std::string inside = key.substr(i + 1, close - i - 1);
      if (inside.empty()) throw bad("empty []");
      s.indexed = true;
      if (std::all_of(inside.begin(), inside.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        const auto [end, ec] =
            std::from_chars(inside.data(), inside.data() + inside.size(), s.index);
        if (ec != std::errc() || end != inside.data() + inside.size()) {
          throw bad("index " + inside + " is too large");
        }
      } else {
        s.by_name = true;
        s.element = inside;
      }
      i = close + 1;
    }
    out.push_back(s);
    if (i == key.size()) break;
    if (key[i] != '.') throw bad("expected '.' after ']'");
    ++i;
    if (i == key.size()) throw bad("ends with '.'");
  }
  return out;
}

}  // namespace

void setConfigValue(TomlValue& root, const std::string& key, const TomlValue& value) {
  const std::vector<Segment> segments = parseKey(key);
  TomlValue* at = &root;
  std::string path;
  for (std::size_t n = 0; n < segments.size(); ++n) {
    const Segment& s = segments[n];
    if (!at->is_table()) {
      throw Error("key '" + key + "': '" + path + "' is not a table");
    }
    path += (path.empty() ? "" : ".") + s.name;
    auto& table = at->as_table();
    const bool last = n + 1 == segments.size();
    if (!s.indexed) {
      if (last) {
        table[s.name] = value;
        return;
      }
      auto it = table.find(s.name);
      if (it == table.end()) it = table.emplace(s.name, TomlValue::table_type{}).first;
      at = &it->second;
      continue;
    }
    const auto it = table.find(s.name);
    if (it == table.end() || !it->second.is_array()) {
      throw Error("key '" + key + "': '" + path + "' is not an array of tables in the file");
    }
    auto& array = it->second.as_array();
    std::size_t pick = s.index;
    if (s.by_name) {
      std::vector<std::string> names;
      pick = array.size();
      for (std::size_t e = 0; e < array.size(); ++e) {
        if (!array[e].is_table()) continue;
        const auto name = array[e].as_table().find("name");
        if (name == array[e].as_table().end() || !name->second.is_string()) continue;
        names.push_back(name->second.as_string().str);
        if (name->second.as_string().str == s.element && pick == array.size()) pick = e;
      }
      if (pick == array.size()) {
        throw Error("key '" + key + "': no element of '" + path + "' is named \"" + s.element +
                    "\" (names: " + joined(names) + ")");
      }
    } else if (pick >= array.size()) {
      throw Error("key '" + key + "': index " + std::to_string(pick) + " out of range ('" + path +
                  "' has " + std::to_string(array.size()) + " elements)");
    }
    path += "[" + (s.by_name ? s.element : std::to_string(pick)) + "]";
    if (last) {
      array[pick] = value;
      return;
    }
    at = &array[pick];
  }
}

std::vector<std::string> splitCommandLineList(const std::string& text, char separator) {
  std::vector<std::string> out;
  std::string current;
  int depth = 0;
  char quote = 0;
  for (char c : text) {
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (c == separator && depth == 0) {
      out.push_back(current);
      current.clear();
      continue;
    }
    current += c;
  }
  out.push_back(current);
  return out;
}

namespace {

/// The same value without its source location, so that messages about it do not point at a
/// line of some other text.
TomlValue withoutLocation(const TomlValue& v) {
  switch (v.type()) {
    case toml::value_t::boolean:
      return TomlValue(v.as_boolean());
    case toml::value_t::integer:
      return TomlValue(v.as_integer());
    case toml::value_t::floating:
      return TomlValue(v.as_floating());
    case toml::value_t::string:
      return TomlValue(v.as_string().str);
    case toml::value_t::array: {
      TomlValue::array_type a;
      for (const auto& e : v.as_array()) a.push_back(withoutLocation(e));
      return TomlValue(std::move(a));
    }
    case toml::value_t::table: {
      TomlValue::table_type t;
      for (const auto& [k, e] : v.as_table()) t.emplace(k, withoutLocation(e));
      return TomlValue(std::move(t));
    }
    default:
      return v;
  }
}

}  // namespace

TomlValue parseCommandLineValue(const std::string& text) {
  // A bare word is taken as a string, but never bytes that are no text: every string of an
  // experiment is UTF-8 (its JSON records and point ids depend on it).
  if (!isValidUtf8(text)) {
    throw Error("value is not valid UTF-8 (strings of experiment files are UTF-8)");
  }
  try {
    // Through parseTomlText, so that the limits of files (nesting, length) hold here too.
    const TomlValue doc = parseTomlText("v = " + text + "\n", "--set");
    return withoutLocation(doc.as_table().at("v"));
  } catch (const std::exception&) {
    return TomlValue(text);
  }
}

void checkConfigKey(const std::string& key) { parseKey(key); }

Override parseOverride(const std::string& argument) {
  const auto eq = argument.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw Error("--set " + argument + ": expected KEY=VALUE or KEY=V1,V2,...");
  }
  if (!isValidUtf8(argument)) {
    throw Error("--set argument: not valid UTF-8 (keys and values of experiment files are UTF-8)");
  }
  return {argument.substr(0, eq), splitCommandLineList(argument.substr(eq + 1))};
}

void applyOverrides(TomlValue& root, const std::vector<std::string>& arguments) {
  for (const auto& argument : arguments) {
    const Override o = parseOverride(argument);
    if (o.values.size() != 1) {
      throw Error("--set " + argument +
                  ": several values make a sweep; run it with `octane sweep`");
    }
    try {
      setConfigValue(root, o.key, parseCommandLineValue(o.values[0]));
    } catch (const Error& e) {
      throw Error("--set " + argument + ": " + e.what());
    }
  }
}

}  // namespace octane::experiments
