// libFuzzer target: label PNGs: the header size bound and the colour or index decoding
// (io/label_image.h).
#include "core/label_set.h"
#include "fuzz_support.h"
#include "io/image_io.h"
#include "io/label_image.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const semap::LabelSet labels = semap::LabelSet::Load("camvid11");
  const auto path = semap::fuzz::WriteInput(data, size, "labels.png");
  semap::fuzz::Expecting([&] { semap::ReadImageSize(path); });
  semap::fuzz::Expecting([&] { semap::ReadLabelImage(path, labels); });
  return 0;
}
