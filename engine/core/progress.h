#pragma once
// Progress reporting and cancellation for long jobs. One Progress object is handed down through
// a job; the front end (terminal line, GUI progress bar) installs a callback and may call
// Cancel() from any thread.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>

namespace semap {

struct ProgressEvent {
  std::string stage;  ///< e.g. "synth", "depth"
  int64_t done = 0;   ///< units finished in this stage
  int64_t total = 0;  ///< units in this stage (0 = unknown)
  double elapsed_s = 0;
  bool finished = false;
};

/// Thread-safe. Callbacks run on the thread that reports and must be quick.
class Progress {
 public:
  using Callback = std::function<void(const ProgressEvent&)>;

  Progress() = default;
  explicit Progress(Callback callback) : callback_(std::move(callback)) {}

  void BeginStage(const std::string& stage, int64_t total);
  /// Adds `units` to the current stage; throws semap::Cancelled when a cancel was requested.
  void Advance(int64_t units = 1);
  /// Like Advance but never throws, for use inside parallel loops (an exception must not leave
  /// an OpenMP region): returns false when a cancel was requested.
  bool TryAdvance(int64_t units = 1);
  void EndStage();

  void Cancel() { cancelled_ = true; }
  bool cancelled() const { return cancelled_; }
  /// Throws semap::Cancelled when Cancel() was called.
  void ThrowIfCancelled() const;

 private:
  void Emit(bool finished);

  Callback callback_;
  std::atomic<bool> cancelled_{false};
  std::mutex mutex_;
  ProgressEvent event_;
  std::chrono::steady_clock::time_point start_{};
};

/// A Progress that reports nothing and is never cancelled, for callers that do not care.
Progress& NullProgress();

}  // namespace semap
