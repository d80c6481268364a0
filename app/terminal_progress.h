#pragma once

#include "core/progress.h"

namespace semap::app {

/// A Progress whose events draw one self-overwriting line on a terminal (stderr), or a line per
/// 10 % when stderr is not a terminal (logs, CI). Ctrl-C requests cancellation: the running job
/// stops at its next check and the command exits with code 130.
class TerminalProgress : public Progress {
 public:
  TerminalProgress();
  ~TerminalProgress();
  TerminalProgress(const TerminalProgress&) = delete;
  TerminalProgress& operator=(const TerminalProgress&) = delete;
};

}  // namespace semap::app
