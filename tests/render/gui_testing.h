#pragma once
// What the render and GUI tests share: the skip without an X server, and the one QApplication
// of a test executable.

#include <gtest/gtest.h>

#include <QApplication>
#include <QStandardPaths>
#include <cstdlib>

#define SEMAP_REQUIRE_DISPLAY()                                                     \
  do {                                                                              \
    if (std::getenv("DISPLAY") == nullptr) GTEST_SKIP() << "no X server (DISPLAY)"; \
  } while (0)

namespace semap::render_testing {

/// The executable's QApplication, made on first use. The viewer's settings go to Qt's test
/// location, not the user's. Never destroyed: Qt tears down its own statics at exit first.
inline QApplication& TestApp() {
  static int argc = 1;
  static char name[] = "semap_gui_tests";
  static char* argv[] = {name, nullptr};
  static QApplication* app = [] {
    QStandardPaths::setTestModeEnabled(true);
    return new QApplication(argc, argv);
  }();
  return *app;
}

}  // namespace semap::render_testing
