#pragma once
// For the workspace's tests: the one QCoreApplication of a test executable (queued signals and
// background jobs need an event loop, not a display).

#include <QCoreApplication>

namespace semap::ui {

/// Made on first use; never destroyed: Qt tears down its own statics at exit first.
inline QCoreApplication& CoreTestApp() {
  static int argc = 1;
  static char name[] = "semap_workspace_tests";
  static char* argv[] = {name, nullptr};
  static auto* app = new QCoreApplication(argc, argv);
  return *app;
}

}  // namespace semap::ui
