// libFuzzer target: PLY meshes and point clouds (io/ply.h).
#include "fuzz_support.h"
#include "io/ply.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = semap::fuzz::WriteInput(data, size, "input.ply");
  semap::fuzz::Expecting([&] { semap::ReadPlyMesh(path); });
  semap::fuzz::Expecting([&] { semap::ReadPlyPointCloud(path); });
  return 0;
}
