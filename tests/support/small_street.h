#pragma once
// The small synthetic street of the engine's sequence tests: 320x120 frames (a KITTI-like
// field of view at a quarter of the focal length), fast to render and to process.

#include "synth/sequence.h"

namespace semap::testing {

inline SynthOptions SmallStreetOptions(int frames) {
  SynthOptions options;
  options.frames = frames;
  options.width = 320;
  options.height = 120;
  options.fx = 180;
  options.cx = 159.5;
  options.cy = 45;
  return options;
}

}  // namespace semap::testing
