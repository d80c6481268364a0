#include "core/logging.h"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace semap {
namespace {

std::mutex& SinkMutex() {
  static std::mutex mutex;
  return mutex;
}
LogSink& Sink() {
  static LogSink sink;
  return sink;
}
std::atomic<int>& Level() {
  static std::atomic<int> level{static_cast<int>(LogLevel::kInfo)};
  return level;
}

const char* Prefix(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug:
      return "debug: ";
    case LogLevel::kInfo:
      return "";
    case LogLevel::kWarning:
      return "warning: ";
    case LogLevel::kError:
      return "error: ";
  }
  return "";
}

}  // namespace

void SetLogSink(LogSink sink) {
  std::lock_guard lock(SinkMutex());
  Sink() = std::move(sink);
}

void SetLogLevel(LogLevel level) { Level() = static_cast<int>(level); }

void Log(LogLevel level, const std::string& message) {
  if (static_cast<int>(level) < Level()) return;
  std::lock_guard lock(SinkMutex());
  if (Sink()) {
    Sink()(level, message);
  } else {
    std::fprintf(stderr, "%s%s\n", Prefix(level), message.c_str());
  }
}

}  // namespace semap
