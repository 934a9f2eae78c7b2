#include "octane/experiments/harness/progress.hpp"

#include <unistd.h>

#include <csignal>
#include <cstdio>

#include "octane/core/error.hpp"

namespace octane::experiments {

namespace {

volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void onInterrupt(int) { g_interrupted = 1; }

}  // namespace

void installInterruptHandler() {
  g_interrupted = 0;
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
}

bool interruptRequested() noexcept { return g_interrupted != 0; }

ProgressReporter::ProgressReporter(bool enabled, double interval)
    : enabled_(enabled), tty_(::isatty(STDERR_FILENO) == 1), interval_(interval) {}

void ProgressReporter::onStart(const std::string& controller, int steps) {
  name_ = controller;
  steps_ = steps;
  start_ = Clock::now();
  last_draw_ = start_;
  drawn_ = false;
}

void ProgressReporter::onStep(int k, int steps) {
  if (g_interrupted != 0) {
    if (drawn_) std::fputc('\n', stderr);
    throw Error("interrupted at step " + std::to_string(k) + " of " + std::to_string(steps) +
                " of '" + name_ + "'");
  }
  if (!enabled_) return;
  const auto now = Clock::now();
  if (!tty_) {
    if (now - last_draw_ < std::chrono::duration<double>(interval_)) return;
    last_draw_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double eta = k > 0 ? elapsed / k * (steps - k) : 0.0;
    std::fprintf(stderr, "octane: %s: step %d/%d (%d%%), %.0f s elapsed, about %.0f s to go\n",
                 name_.c_str(), k, steps, steps > 0 ? 100 * k / steps : 100, elapsed, eta);
    std::fflush(stderr);
    return;
  }
  if (now - last_draw_ < std::chrono::milliseconds(100)) return;
  if (!drawn_ && now - start_ < std::chrono::milliseconds(500)) return;
  last_draw_ = now;
  drawn_ = true;
  draw(k, steps);
}

void ProgressReporter::onFinish(const RunRecord& record) {
  if (drawn_) {
    draw(record.steps(), steps_);
    std::fputc('\n', stderr);
  }
  // A run cut short by its plant is recorded as such; say so even with --quiet.
  if (record.end != RunEnd::Completed) {
    std::fprintf(stderr, "octane: warning: %s\n", record.end_message.c_str());
  }
}

void ProgressReporter::draw(int k, int steps) const {
  constexpr int kWidth = 30;
  const int filled = steps > 0 ? static_cast<int>(static_cast<long>(kWidth) * k / steps) : kWidth;
  char bar[kWidth + 1];
  for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '#' : '.';
  bar[kWidth] = '\0';
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  std::fprintf(stderr, "\r%s [%s] %3d%% %.1f s", name_.c_str(), bar,
               steps > 0 ? 100 * k / steps : 100, elapsed);
  std::fflush(stderr);
}

}  // namespace octane::experiments
