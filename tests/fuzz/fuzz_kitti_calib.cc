// libFuzzer target: KITTI calib.txt (io/kitti.h).
#include "fuzz_support.h"
#include "io/kitti.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = semap::fuzz::WriteInput(data, size, "calib.txt");
  semap::fuzz::Expecting([&] { semap::ReadKittiCalib(path); });
  return 0;
}
