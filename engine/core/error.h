#pragma once
// Errors in three tiers (docs/ARCHITECTURE.md):
//  - programmer invariants: SEMAP_CHECK (aborts in debug-check builds, throws InternalError
//    otherwise so that code the GUI calls never aborts);
//  - bad input or options: semap::Error, with a message a user can act on, naming the file;
//  - algorithm outcomes: reported in each algorithm's Summary, not thrown.

#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>

namespace semap {

/// Bad input or options. what() is a complete sentence for the user, e.g.
/// "data/calib.txt: line 2 (P1): expected 12 numbers, found 11".
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  /// "<path>: <problem>"
  Error(const std::filesystem::path& file, const std::string& problem)
      : std::runtime_error(file.string() + ": " + problem) {}
};

/// The user asked the job to stop (Progress::Cancel); not a failure.
class Cancelled : public Error {
 public:
  Cancelled() : Error("cancelled") {}
};

/// A broken invariant inside Semap (a bug), raised by SEMAP_CHECK in non-debug builds.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace detail {
[[noreturn]] void CheckFailed(const char* condition, const char* file, int line,
                              const std::string& message);
}  // namespace detail

}  // namespace semap

/// SEMAP_CHECK(cond) << "context"; the streamed context is only built on failure. A check that
/// holds costs one test of `cond` (the stream is made only when it fails), so checks may sit in
/// per-pixel loops.
#define SEMAP_CHECK(condition)                                                                    \
  for (bool semap_check_ok_ = static_cast<bool>(condition); !semap_check_ok_;)                    \
    for (std::ostringstream semap_check_stream_;;                                                 \
         ::semap::detail::CheckFailed(#condition, __FILE__, __LINE__, semap_check_stream_.str())) \
  semap_check_stream_ << ""
