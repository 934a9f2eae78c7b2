#include "octane/experiments/harness/files.hpp"

#include <openssl/evp.h>
#include <unistd.h>

#include <cctype>
#include <fstream>
#include <iterator>
#include <memory>
#include <system_error>

#include "octane/core/error.hpp"
#include "octane/experiments/harness/recorder.hpp"

namespace octane::experiments {

namespace fs = std::filesystem;

namespace {

/// An OpenSSL SHA-256 in progress.
class Sha256 {
 public:
  Sha256() : ctx_(EVP_MD_CTX_new(), EVP_MD_CTX_free) {
    if (!ctx_ || EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr) != 1) fail();
  }
  void update(const char* data, std::size_t size) {
    if (size > 0 && EVP_DigestUpdate(ctx_.get(), data, size) != 1) fail();
  }
  /// The digest in lower-case hex (64 digits).
  std::string hex() {
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int length = 0;
    if (EVP_DigestFinal_ex(ctx_.get(), digest, &length) != 1) fail();
    static const char* digits = "0123456789abcdef";
    std::string out;
    for (unsigned int k = 0; k < length; ++k) {
      out += digits[digest[k] >> 4];
      out += digits[digest[k] & 15];
    }
    return out;
  }

 private:
  [[noreturn]] static void fail() { throw Error("OpenSSL's SHA-256 failed"); }
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx_;
};

}  // namespace

std::string sha256Hex(const std::string& bytes) {
  Sha256 sha;
  sha.update(bytes.data(), bytes.size());
  return sha.hex();
}

std::string sha256File(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot be read");
  Sha256 sha;
  std::vector<char> buffer(1 << 16);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    sha.update(buffer.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw Error(path.string() + ": cannot be read");
  return sha.hex();
}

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
