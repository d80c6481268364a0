// libFuzzer target: scene edit lists (io/scene_edits.h).
#include "fuzz_support.h"
#include "io/scene_edits.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = semap::fuzz::WriteInput(data, size, "edits.json");
  semap::fuzz::Expecting([&] { semap::SceneEdits::Load(path); });
  return 0;
}
