// The viewer's performance: time to open a project or a large mesh as `semap view` does (read
// the PLY, colours, VTK arrays, map and octree, first frame) and the offscreen render time per
// frame of it, orbiting, full and through the level-of-detail proxy. Needs an X server:
//   xvfb-run -a -s "-screen 0 1920x1080x24" build/release/bench/semap_bench_view ...
//
//   semap_bench_view [--project DIR | --mesh FILE.ply | --faces N] [--frames N] [--size WxH]
//   semap_bench_view --startup DIR     (seconds from launch to the first window and the mesh)
// Prints JSON (docs/viewer.md has the figures).

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "core/error.h"
#include "ui/render_command.h"

int main(int argc, char** argv) {
  semap::ui::BenchViewRequest request;
  try {
    for (int i = 1; i + 1 < argc; i += 2) {
      const std::string flag = argv[i], value = argv[i + 1];
      if (flag == "--project") {
        request.project = value;
      } else if (flag == "--mesh") {
        request.mesh = value;
      } else if (flag == "--faces") {
        request.faces = std::stoi(value);
      } else if (flag == "--startup") {
        request.startup = value;
      } else if (flag == "--frames") {
        request.frames = std::stoi(value);
      } else if (flag == "--size" &&
                 std::sscanf(value.c_str(), "%dx%d", &request.width, &request.height) == 2) {
      } else {
        throw semap::Error(
            "unknown option " + flag + " " + value +
            " (--project DIR | --mesh FILE | --faces N, --frames N, --size WxH; --startup DIR)");
      }
    }
    if (argc % 2 == 0)
      throw semap::Error(std::string("option ") + argv[argc - 1] + " needs a value");
    semap::ui::RunBenchView(request);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "semap_bench_view: %s\n", e.what());
    return 1;
  }
  return 0;
}
