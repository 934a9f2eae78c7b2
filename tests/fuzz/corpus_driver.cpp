// The deterministic pass of a fuzz target, for `make test` (built with the project's compiler,
// no libFuzzer): feeds every file of the corpus folders given on the command line to
// LLVMFuzzerTestOneInput, then a fixed set of mutations of each (truncations, byte flips,
// deleted and repeated spans from a seeded generator). An input that makes the target throw
// anything but octane::Error (which the target catches) or crash fails the test.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

int run(const std::string& input, const std::string& what) {
  try {
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
  } catch (const std::exception& e) {
    std::cerr << "FAIL " << what << ": uncaught exception: " << e.what() << "\n";
    return 1;
  } catch (...) {
    std::cerr << "FAIL " << what << ": uncaught non-standard exception\n";
    return 1;
  }
  return 0;
}

// A small linear congruential generator: the same mutations on every machine.
struct Lcg {
  std::uint64_t state;
  std::uint64_t next() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return state >> 33;
  }
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }
};

std::vector<std::string> mutations(const std::string& s, int count) {
  std::vector<std::string> out;
  Lcg gen{s.size() * 2654435761ULL + 1};
  for (std::size_t cut : {s.size() / 2, s.size() / 3, s.size() > 1 ? s.size() - 1 : 0}) {
    out.push_back(s.substr(0, cut));
  }
  const char specials[] = {'\0', '"', '[', ']', '=', '{', '}', ',', '\n', '-', '9', 'e', '.'};
  for (int i = 0; i < count && !s.empty(); ++i) {
    std::string m = s;
    switch (gen.below(4)) {
      case 0:
        m[gen.below(m.size())] = specials[gen.below(sizeof specials)];
        break;
      case 1:
        m[gen.below(m.size())] ^= static_cast<char>(1u << gen.below(8));
        break;
      case 2: {
        const std::size_t at = gen.below(m.size());
        m.erase(at, 1 + gen.below(std::min<std::size_t>(16, m.size() - at)));
        break;
      }
      default: {
        const std::size_t at = gen.below(m.size());
        const std::size_t n = 1 + gen.below(std::min<std::size_t>(32, m.size() - at));
        m.insert(gen.below(m.size()), m.substr(at, n));
        break;
      }
    }
    out.push_back(std::move(m));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int mutations_per_file = 16;
  std::vector<std::filesystem::path> files;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--mutations=", 0) == 0) {
      mutations_per_file = std::stoi(arg.substr(12));
      continue;
    }
    if (std::filesystem::is_directory(arg)) {
      for (const auto& e : std::filesystem::directory_iterator(arg)) {
        if (e.is_regular_file()) files.push_back(e.path());
      }
    } else {
      files.emplace_back(arg);
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::cerr << "usage: " << argv[0] << " [--mutations=N] CORPUS_DIR_OR_FILE...\n";
    return 2;
  }
  int failures = 0;
  long inputs = 0;
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    failures += run(text, f.string());
    ++inputs;
    int k = 0;
    for (const std::string& m : mutations(text, mutations_per_file)) {
      failures += run(m, f.string() + " (mutation " + std::to_string(k++) + ")");
      ++inputs;
    }
  }
  std::cout << inputs << " inputs from " << files.size() << " corpus files, " << failures
            << " failures\n";
  return failures == 0 ? 0 : 1;
}
