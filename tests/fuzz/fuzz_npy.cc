// libFuzzer target: .npy class scores (io/class_scores.h).
#include "fuzz_support.h"
#include "io/class_scores.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = semap::fuzz::WriteInput(data, size, "000000.npy");
  semap::fuzz::Expecting([&] { semap::ReadClassScores(path); });
  return 0;
}
