// libFuzzer target: label-set JSON (core/label_set.h).
#include "core/label_set.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = semap::fuzz::WriteInput(data, size, "labels.json");
  semap::fuzz::Expecting([&] { semap::LabelSet::FromFile(path); });
  return 0;
}
