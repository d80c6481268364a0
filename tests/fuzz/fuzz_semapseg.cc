// libFuzzer target: .semapseg segmentation models (segmentation/segmentation_model.h).
#include "fuzz_support.h"
#include "segmentation/segmentation_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = semap::fuzz::WriteInput(data, size, "model.semapseg");
  semap::fuzz::Expecting([&] { semap::SegmentationModel::Load(path); });
  return 0;
}
