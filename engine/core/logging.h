#pragma once
// Minimal leveled logging with a replaceable sink (stderr by default; the GUI installs its
// log panel). Thread-safe.

#include <functional>
#include <sstream>
#include <string>

namespace semap {

enum class LogLevel { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3 };

using LogSink = std::function<void(LogLevel, const std::string&)>;

void SetLogSink(LogSink sink);  ///< nullptr restores the stderr sink
void SetLogLevel(LogLevel level);
void Log(LogLevel level, const std::string& message);

inline void LogInfo(const std::string& m) { Log(LogLevel::kInfo, m); }
inline void LogWarning(const std::string& m) { Log(LogLevel::kWarning, m); }

}  // namespace semap
