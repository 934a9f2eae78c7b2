#pragma once
/// @file
/// The file primitives every results folder is written with: nothing appears half-written (each
/// file is written aside and renamed), and the CSV the harness writes reads back.

#include <filesystem>
#include <string>
#include <vector>

namespace octane::experiments {

/// Writes `text` to `path` through a temporary file in the same folder and a rename. Throws
/// octane::Error naming the file when it cannot be written.
void writeFileAtomically(const std::filesystem::path& path, const std::string& text);

/// The whole content of a file ("" when it cannot be read).
std::string readTextFile(const std::filesystem::path& path);

/// The host name made file-safe (letters, digits, '-'), so that processes on several machines
/// sharing one folder never write the same temporary file.
std::string fileSafeHostName();

/// SHA-256 (OpenSSL) of `bytes`, 64 lower-case hex digits.
std::string sha256Hex(const std::string& bytes);
/// SHA-256 of a file's bytes, read in blocks (a program or a plug-in of any size), 64 lower-case
/// hex digits. Throws octane::Error naming the file when it cannot be read.
std::string sha256File(const std::filesystem::path& path);

/// Parses RFC 4180 CSV text into rows of fields.
std::vector<std::vector<std::string>> parseCsv(const std::string& text);

}  // namespace octane::experiments
