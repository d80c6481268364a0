#include "core/progress.h"

#include "core/error.h"

namespace semap {

void Progress::BeginStage(const std::string& stage, int64_t total) {
  ThrowIfCancelled();
  std::lock_guard lock(mutex_);
  event_ = ProgressEvent{stage, 0, total, 0, false};
  start_ = std::chrono::steady_clock::now();
  Emit(false);
}

void Progress::Advance(int64_t units) {
  if (!TryAdvance(units)) throw Cancelled();
}

bool Progress::TryAdvance(int64_t units) {
  std::lock_guard lock(mutex_);
  event_.done += units;
  Emit(false);
  return !cancelled_;
}

void Progress::EndStage() {
  std::lock_guard lock(mutex_);
  Emit(true);
}

void Progress::ThrowIfCancelled() const {
  if (cancelled_) throw Cancelled();
}

void Progress::Emit(bool finished) {
  event_.elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  event_.finished = finished;
  if (callback_) callback_(event_);
}

Progress& NullProgress() {
  thread_local Progress progress;
  return progress;
}

}  // namespace semap
