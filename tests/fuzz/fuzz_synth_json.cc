// libFuzzer target: synth.json (synth/sequence.h).
#include "fuzz_support.h"
#include "synth/sequence.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  semap::fuzz::WriteInput(data, size, "synth/synth.json");
  semap::fuzz::Expecting(
      [&] { semap::SynthOptions::OfSequence(semap::fuzz::ScratchDir() / "synth"); });
  return 0;
}
