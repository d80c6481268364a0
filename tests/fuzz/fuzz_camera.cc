// libFuzzer target: viewer camera files (ui/workspace/view_camera.h).
#include "fuzz_support.h"
#include "ui/workspace/view_camera.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = semap::fuzz::WriteInput(data, size, "camera.json");
  semap::fuzz::Expecting([&] { semap::ui::ReadViewCamera(path); });
  return 0;
}
