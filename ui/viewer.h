#pragma once
// `semap view`: the desktop viewer's entry point. No Qt or VTK in this header; app/ includes it.

#include <string>

namespace semap::ui {

struct ViewerOptions {
  std::string path;        ///< project folder or dataset to open; empty: none
  int frame = -1;          ///< frame to show first; -1: the first
  std::string tab;         ///< "image" or "overhead": the 2D view shown first
  std::string screenshot;  ///< when set: save the window to this PNG once drawn, then quit
};

/// Runs the viewer until its window closes. Returns the application's exit code.
int RunViewer(int argc, char** argv, const ViewerOptions& options);

}  // namespace semap::ui
