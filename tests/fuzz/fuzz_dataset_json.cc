// libFuzzer target: dataset.json manifests (io/dataset.h).
#include "fuzz_support.h"
#include "io/dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  semap::fuzz::WriteInput(data, size, "dataset/dataset.json");
  semap::fuzz::Expecting([&] { semap::Dataset::Open(semap::fuzz::ScratchDir() / "dataset"); });
  return 0;
}
