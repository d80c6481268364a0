#pragma once
// Frame-parallel loops that survive exceptions and cancels. Include from a module compiled with
// OpenMP (PRIVATE_DEPS OpenMP::OpenMP_CXX); without it the loop runs serially.

#include <cstddef>
#include <exception>
#include <vector>

#include "core/error.h"
#include "core/progress.h"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace semap {

/// Runs body(item, thread) over `items` in parallel (one item at a time per thread, thread in
/// [0, omp_get_max_threads())), advancing `progress` once per item. The first exception is
/// rethrown after the loop (an exception must not leave an OpenMP region); a cancel stops the
/// loop and throws semap::Cancelled.
template <typename Body>
void ParallelFrames(const std::vector<int>& items, Progress& progress, const Body& body) {
  std::exception_ptr failure;
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t k = 0; k < items.size(); ++k) {
    bool stop = false;
#pragma omp critical(semap_parallel_frames)
    stop = failure != nullptr;
    if (stop) continue;
    try {
#ifdef _OPENMP
      const int thread = omp_get_thread_num();
#else
      const int thread = 0;
#endif
      body(items[k], thread);
      if (!progress.TryAdvance()) throw Cancelled();
    } catch (...) {
#pragma omp critical(semap_parallel_frames)
      if (failure == nullptr) failure = std::current_exception();
    }
  }
  if (failure != nullptr) std::rethrow_exception(failure);
}

/// Threads ParallelFrames may use (size per-thread scratch with it).
inline int MaxParallelThreads() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

}  // namespace semap
