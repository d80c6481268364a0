// libFuzzer target: KITTI times.txt (io/kitti.h).
#include "fuzz_support.h"
#include "io/kitti.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = semap::fuzz::WriteInput(data, size, "times.txt");
  semap::fuzz::Expecting([&] { semap::ReadKittiTimes(path); });
  return 0;
}
