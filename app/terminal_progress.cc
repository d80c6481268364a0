#include "terminal_progress.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>

namespace semap::app {
namespace {

std::atomic<Progress*> g_active{nullptr};

void OnInterrupt(int /*signal*/) {
  if (Progress* p = g_active.load()) p->Cancel();
}

void Draw(const ProgressEvent& e) {
  static const bool tty = isatty(STDERR_FILENO) != 0;
  static int last_decile = -1;
  const double fraction = e.total > 0 ? static_cast<double>(e.done) / e.total : 0.0;
  if (tty) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth);
    std::fprintf(stderr, "\r%-8s [%.*s%*s] %lld/%lld  %.1f s", e.stage.c_str(), filled,
                 "##############################", kWidth - filled, "",
                 static_cast<long long>(e.done), static_cast<long long>(e.total), e.elapsed_s);
    if (e.finished) std::fprintf(stderr, "\n");
    std::fflush(stderr);
    return;
  }
  const int decile = static_cast<int>(fraction * 10);
  if (e.done == 0) last_decile = -1;
  if (e.finished || decile != last_decile) {
    std::fprintf(stderr, "%s: %lld/%lld (%.1f s)%s\n", e.stage.c_str(),
                 static_cast<long long>(e.done), static_cast<long long>(e.total), e.elapsed_s,
                 e.finished ? " done" : "");
    last_decile = decile;
  }
}

}  // namespace

TerminalProgress::TerminalProgress() : Progress(Draw) {
  g_active = this;
  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);
}

TerminalProgress::~TerminalProgress() {
  g_active = nullptr;
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

}  // namespace semap::app
