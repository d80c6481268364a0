// libFuzzer target: KITTI pose files (io/kitti.h).
#include "fuzz_support.h"
#include "io/kitti.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = semap::fuzz::WriteInput(data, size, "00.txt");
  semap::fuzz::Expecting([&] { semap::ReadKittiPoses(path); });
  return 0;
}
