// libFuzzer target: recursive labeller models (recursive/knn_model.h).
#include "fuzz_support.h"
#include "recursive/knn_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = semap::fuzz::WriteInput(data, size, "model.srk");
  semap::fuzz::Expecting([&] { semap::RecursiveModel::Load(path); });
  return 0;
}
