// libFuzzer target: .sot semantic octrees (octree/semantic_octree.h).
#include "fuzz_support.h"
#include "octree/semantic_octree.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = semap::fuzz::WriteInput(data, size, "octree.sot");
  semap::fuzz::Expecting([&] { semap::SemanticOctree::Read(path); });
  return 0;
}
