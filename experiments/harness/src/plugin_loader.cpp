#include "octane/experiments/harness/plugin_loader.hpp"

#include <dlfcn.h>
#include <elf.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <system_error>
#include <utility>

#include "octane/core/error.hpp"
#include "octane/experiments/harness/files.hpp"
#include "octane/experiments/harness/plugin.hpp"

namespace octane::experiments {

namespace fs = std::filesystem;

namespace {

constexpr const char* kEntryPoint = "octane_plugin_register";
constexpr const char* kStampSection = ".octane_plugin_abi";
constexpr std::size_t kMaxStampSize = 4096;

/// "plug-in '<path>': "
std::string prefix(const fs::path& path) {
  std::string p = "plug-in '";
  p.append(path.string()).append("': ");
  return p;
}

std::map<std::string, std::string> stampFields(const std::string& stamp) {
  std::map<std::string, std::string> fields;
  std::istringstream in(stamp);
  for (std::string field; std::getline(in, field, ';');) {
    const auto eq = field.find('=');
    if (eq == std::string::npos) continue;
    fields[field.substr(0, eq)] = field.substr(eq + 1);
  }
  return fields;
}

/// The ABI stamp in the file's section `.octane_plugin_abi`; nullopt when the file is an ELF
/// object without one. octane::Error when it is not a 64-bit little-endian ELF file.
std::optional<std::string> readStamp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(prefix(path) + "cannot be read");
  const auto fail = [&]() -> Error {
    return Error(prefix(path) + "not a shared library (expected a 64-bit ELF file)");
  };
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  Elf64_Ehdr header{};
  if (size < sizeof header || !in.read(reinterpret_cast<char*>(&header), sizeof header)) {
    throw fail();
  }
  if (std::memcmp(header.e_ident, ELFMAG, SELFMAG) != 0 || header.e_ident[EI_CLASS] != ELFCLASS64 ||
      header.e_ident[EI_DATA] != ELFDATA2LSB || header.e_shentsize != sizeof(Elf64_Shdr)) {
    throw fail();
  }
  const auto section = [&](std::uint64_t index) {
    Elf64_Shdr s{};
    const std::uint64_t at = header.e_shoff + index * sizeof(Elf64_Shdr);
    if (index >= header.e_shnum || at + sizeof s > size) throw fail();
    in.seekg(static_cast<std::streamoff>(at));
    if (!in.read(reinterpret_cast<char*>(&s), sizeof s)) throw fail();
    return s;
  };
  const auto bytes = [&](std::uint64_t offset, std::uint64_t count) {
    if (offset > size || count > size - offset) throw fail();
    std::string out(count, '\0');
    in.seekg(static_cast<std::streamoff>(offset));
    if (count > 0 && !in.read(out.data(), static_cast<std::streamsize>(count))) throw fail();
    return out;
  };
  const Elf64_Shdr names = section(header.e_shstrndx);
  const std::string strings = bytes(names.sh_offset, names.sh_size);
  for (std::uint64_t i = 0; i < header.e_shnum; ++i) {
    const Elf64_Shdr s = section(i);
    if (s.sh_name >= strings.size()) continue;
    if (std::strcmp(strings.c_str() + s.sh_name, kStampSection) != 0) continue;
    std::string stamp = bytes(s.sh_offset, std::min<std::uint64_t>(s.sh_size, kMaxStampSize));
    const auto nul = stamp.find('\0');
    if (nul != std::string::npos) stamp.resize(nul);
    return stamp;
  }
  return std::nullopt;
}

std::string dlerrorText() {
  const char* e = ::dlerror();
  return e == nullptr ? std::string("unknown dlerror") : std::string(e);
}

struct Loaded {
  std::mutex mutex;
  std::vector<PluginInfo> plugins;
  std::vector<void*> handles;  ///< never closed: the factories' code lives in them
};

Loaded& loaded() {
  static Loaded* l = new Loaded();  // never destroyed: factories may run in static destructors
  return *l;
}

std::string describeField(const std::string& key) {
  if (key == "octane-plugin-abi") return "stamp format";
  if (key == "octane") return "octane version";
  if (key == "gxx_abi") return "C++ ABI (__GXX_ABI_VERSION)";
  if (key == "cxx11_abi") return "libstdc++ string ABI (_GLIBCXX_USE_CXX11_ABI)";
  if (key == "glibcxx_debug") return "libstdc++ debug mode (_GLIBCXX_DEBUG)";
  if (key == "eigen") return "Eigen version";
  if (key == "eigen_max_align_bytes") return "Eigen alignment (EIGEN_MAX_ALIGN_BYTES)";
  if (key == "eigen_max_static_align_bytes") {
    return "Eigen fixed-size alignment (EIGEN_MAX_STATIC_ALIGN_BYTES)";
  }
  if (key == "eigen_simd") return "Eigen vector instructions (-march)";
  return key;
}

}  // namespace

std::string programPluginAbi() { return OCTANE_PLUGIN_ABI_STAMP; }

std::string pluginAbiMismatch(const std::string& program, const std::string& plugin) {
  const auto want = stampFields(program);
  const auto have = stampFields(plugin);
  std::string out;
  const auto add = [&](const std::string& key, const std::string& value,
                       const std::string& expected) {
    if (!out.empty()) out += ", ";
    out.append(describeField(key)).append(" ").append(value.empty() ? "(none)" : value);
    out.append(" (the program: ").append(expected.empty() ? "(none)" : expected).append(")");
  };
  for (const auto& [key, value] : want) {
    if (key == "name") continue;
    const auto it = have.find(key);
    const std::string found = it == have.end() ? std::string() : it->second;
    if (found != value) add(key, found, value);
  }
  for (const auto& [key, value] : have) {
    if (key != "name" && want.find(key) == want.end()) add(key, value, "");
  }
  return out;
}

PluginInfo loadPlugin(const fs::path& given, ExperimentRegistry& registry) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(given, ec);
  const fs::path path = ec ? given : absolute;
  if (!fs::is_regular_file(path, ec)) {
    // dlopen says why (no such file, a folder, no permission) in its own words.
    ::dlerror();
    void* h = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    const std::string why = h == nullptr ? dlerrorText() : std::string("not a regular file");
    if (h != nullptr) ::dlclose(h);
    throw Error(prefix(given) + "cannot be loaded: " + why);
  }
  const fs::path canonical = fs::canonical(path);
  const auto& mine = registry.plugins();
  if (std::find(mine.begin(), mine.end(), canonical) != mine.end()) {
    for (const auto& p : loadedPlugins()) {
      if (p.path == canonical) return p;
    }
  }

  const std::optional<std::string> stamp = readStamp(canonical);
  if (stamp) {
    const std::string mismatch = pluginAbiMismatch(programPluginAbi(), *stamp);
    if (!mismatch.empty()) {
      throw Error(prefix(canonical) + "built for another octane or ABI: " + mismatch +
                  "; rebuild it against this octane installation (find_package(octane) of the "
                  "same version and build options)");
    }
  }
  ::dlerror();
  void* handle = ::dlopen(canonical.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    std::string why = dlerrorText();
    if (why.find("undefined symbol") != std::string::npos) {
      why +=
          " (octane's symbols come from the program: it must be built with "
          "octane_enable_plugins(<target>), as the `octane` program is)";
    }
    throw Error(prefix(canonical) + "cannot be loaded: " + why);
  }
  ::dlerror();
  void* entry = ::dlsym(handle, kEntryPoint);
  if (entry == nullptr || !stamp) {
    const std::string why = entry == nullptr ? dlerrorText() : std::string("no ABI stamp");
    ::dlclose(handle);
    throw Error(prefix(canonical) + "not an octane plug-in: no entry point " + kEntryPoint + " (" +
                why +
                "); a plug-in defines it with OCTANE_PLUGIN(registry) { ... } "
                "(octane/experiments/harness/plugin.hpp) and is built with octane_add_plugin");
  }

  PluginInfo info;
  info.path = canonical;
  info.sha256 = sha256File(canonical);
  info.abi = *stamp;
  info.name = stampFields(*stamp)["name"];
  if (info.name.empty()) {
    info.name = canonical.stem().string();
    if (info.name.rfind("lib", 0) == 0 && info.name.size() > 3) info.name = info.name.substr(3);
  }
  {
    Loaded& l = loaded();
    const std::lock_guard<std::mutex> lock(l.mutex);
    l.handles.push_back(handle);
  }

  using Entry = void (*)(ExperimentRegistry&);
  const auto call = reinterpret_cast<Entry>(entry);
  std::string source = "plug-in ";
  source.append(canonical.string());
  const std::string before = registry.currentSource();
  registry.setSource(source);
  try {
    call(registry);
  } catch (const std::exception& e) {
    registry.setSource(before);
    throw Error(prefix(canonical) + e.what());
  }
  registry.setSource(before);
  registry.addPlugin(canonical);
  {
    Loaded& l = loaded();
    const std::lock_guard<std::mutex> lock(l.mutex);
    const bool known = std::any_of(l.plugins.begin(), l.plugins.end(),
                                   [&](const PluginInfo& p) { return p.path == canonical; });
    if (!known) l.plugins.push_back(info);
  }
  return info;
}

std::vector<PluginInfo> loadPlugins(const std::vector<fs::path>& paths,
                                    ExperimentRegistry& registry) {
  std::vector<PluginInfo> out;
  for (const auto& p : paths) out.push_back(loadPlugin(p, registry));
  return out;
}

std::vector<fs::path> pluginPaths(const TomlValue& root, const fs::path& file) {
  std::vector<fs::path> out;
  if (!root.is_table() || root.as_table().count("plugins") == 0) return out;
  ConfigNode node(root, file.filename().string(), "");
  const std::vector<std::string> items = node.strings("plugins", {});
  std::error_code ec;
  fs::path folder = fs::absolute(file, ec).parent_path();
  for (const auto& item : items) {
    if (item.empty()) {
      throw node.error("plugins", "expected paths of plug-ins (shared libraries), got \"\"");
    }
    const fs::path p(item);
    out.push_back(p.is_absolute() ? p : (folder / p).lexically_normal());
  }
  return out;
}

std::vector<fs::path> pluginPaths(const fs::path& file) {
  return pluginPaths(parseTomlFile(file), file);
}

void setPluginPaths(TomlValue& root, const std::vector<fs::path>& paths) {
  if (!root.is_table()) return;
  auto& table = root.as_table();
  if (paths.empty()) {
    table.erase("plugins");
    return;
  }
  TomlValue::array_type list;
  for (const auto& p : paths) list.emplace_back(fs::absolute(p).lexically_normal().string());
  table["plugins"] = TomlValue(std::move(list));
}

std::vector<PluginInfo> loadedPlugins() {
  Loaded& l = loaded();
  const std::lock_guard<std::mutex> lock(l.mutex);
  return l.plugins;
}

nlohmann::json pluginsJson() {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& p : loadedPlugins()) {
    list.push_back({{"name", p.name}, {"path", p.path.string()}, {"sha256", p.sha256}});
  }
  return list;
}

std::string programSha256() {
  static const std::string hash = [] {
    try {
      return sha256File("/proc/self/exe");
    } catch (const Error&) {
      return std::string("unknown");
    }
  }();
  return hash;
}

std::string provenance(const std::string& revision, bool with_program) {
  std::string out = revision;
  for (const auto& p : loadedPlugins())
    out.append("\nplugin ").append(p.name).append(" ").append(p.sha256);
  if (with_program) out.append("\nprogram ").append(programSha256());
  return out;
}

}  // namespace octane::experiments
