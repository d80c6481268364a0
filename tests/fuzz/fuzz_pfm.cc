// libFuzzer target: PFM depth and disparity images (io/pfm.h).
#include "fuzz_support.h"
#include "io/pfm.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = semap::fuzz::WriteInput(data, size, "input.pfm");
  semap::fuzz::Expecting([&] { semap::ReadPfm(path); });
  return 0;
}
