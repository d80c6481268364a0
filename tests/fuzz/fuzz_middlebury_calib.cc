// libFuzzer target: Middlebury calib.txt (io/middlebury.h).
#include "fuzz_support.h"
#include "io/middlebury.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = semap::fuzz::WriteInput(data, size, "calib.txt");
  semap::fuzz::Expecting([&] { semap::ReadMiddleburyCalib(path); });
  return 0;
}
