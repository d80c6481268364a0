// libFuzzer target: KITTI velodyne scans (io/kitti.h).
#include "fuzz_support.h"
#include "io/kitti.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = semap::fuzz::WriteInput(data, size, "000000.bin");
  semap::fuzz::Expecting([&] { semap::ReadVelodyneScan(path); });
  return 0;
}
