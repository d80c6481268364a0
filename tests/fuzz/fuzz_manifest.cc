// libFuzzer target: project manifests (io/project.h).
#include "fuzz_support.h"
#include "io/project.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  semap::fuzz::WriteInput(data, size, "project/manifest.json");
  semap::fuzz::Expecting([&] { semap::Project::Open(semap::fuzz::ScratchDir() / "project"); });
  return 0;
}
