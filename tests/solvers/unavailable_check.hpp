#pragma once
// What the check programs of build_without_adapter.sh share (tests/solvers/<adapter>/
// unavailable_check.cpp): each runs a few checks on an adapter built as its stub and exits 0 when
// all of them hold. Plain C++ with no test framework: the build without the adapter builds only
// octane's libraries.
#include <cstdio>
#include <string>

#include "octane/core/error.hpp"

namespace octane::testing {

class UnavailableCheck {
 public:
  /// Records one check and prints it ("ok: what" or "FAILED: what").
  void check(bool ok, const char* what) {
    std::printf("%s: %s\n", ok ? "ok" : "FAILED", what);
    ++(ok ? passed_ : failed_);
  }

  /// f() must throw octane::Error saying "<library> is not available in this build".
  template <class F>
  void refuses(const char* what, const char* library, F&& f) {
    throwsContaining(what, std::string(library) + " is not available in this build", f);
  }

  /// f() must throw octane::Error whose message names field (settings still validated).
  template <class F>
  void rejects(const char* what, const char* field, F&& f) {
    throwsContaining(what, field, f);
  }

  /// Prints the summary; the program's exit code.
  int result() const {
    std::printf("%d passed, %d failed\n", passed_, failed_);
    return failed_ == 0 ? 0 : 1;
  }

 private:
  template <class F>
  void throwsContaining(const char* what, const std::string& text, F& f) {
    try {
      f();
      check(false, what);
    } catch (const Error& e) {
      std::printf("  %s\n", e.what());
      check(std::string(e.what()).find(text) != std::string::npos, what);
    }
  }

  int passed_ = 0;
  int failed_ = 0;
};

}  // namespace octane::testing
