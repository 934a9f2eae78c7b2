#include "octane/experiments/harness/files.hpp"

#include <unistd.h>

#include <cctype>
#include <fstream>
#include <iterator>
#include <system_error>

#include "octane/core/error.hpp"
#include "octane/experiments/harness/recorder.hpp"

namespace octane::experiments {

namespace fs = std::filesystem;

std::string fileSafeHostName() {
  char buffer[256] = {};
  if (::gethostname(buffer, sizeof buffer - 1) != 0) return "host";
  std::string h = buffer;
  for (char& c : h) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-')) c = '_';
  }
  return h;
}

void writeFileAtomically(const fs::path& path, const std::string& text) {
  // Built by appending: g++ 12 warns falsely (-Wrestrict) on the chain of operator+.
  std::string name = ".";
  name.append(path.filename().string()).append(".tmp-").append(fileSafeHostName());
  name.append("-").append(std::to_string(::getpid()));
  const fs::path aside = path.parent_path() / name;
  writeTextFile(aside, text);
  std::error_code ec;
  fs::rename(aside, path, ec);
  if (ec) {
    fs::remove(aside, ec);
    throw Error("cannot rename a file into '" + path.string() + "'");
  }
}

std::vector<std::vector<std::string>> parseCsv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false;
  bool any = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        field += c;
      }
      continue;
    }
    if (c == '"') {
      quoted = true;
      any = true;
    } else if (c == ',') {
      row.push_back(field);
      field.clear();
      any = true;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      if (any || !field.empty()) {
        row.push_back(field);
        rows.push_back(row);
      }
      row.clear();
      field.clear();
      any = false;
    } else {
      field += c;
      any = true;
    }
  }
  if (any || !field.empty()) {
    row.push_back(field);
    rows.push_back(row);
  }
  return rows;
}

std::string readTextFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace octane::experiments
