#pragma once
// The small synthetic street of the engine's sequence tests: 320x120 frames (a KITTI-like
// field of view at a quarter of the focal length), fast to render and to process.

#include <gtest/gtest.h>

#include <filesystem>

#include "core/progress.h"
#include "io/dataset.h"
#include "synth/sequence.h"
#include "testing.h"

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

/// A fixture whose test suite shares one small street of `Frames` frames, written once.
template <int Frames>
class SmallStreetTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir;
    WriteSynthSequence(SmallStreetOptions(Frames), dir_->path() / "street", NullProgress());
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static Dataset Street() { return Dataset::Open(dir_->path() / "street"); }
  /// The suite's scratch folder (the street is its "street").
  static const std::filesystem::path& Dir() { return dir_->path(); }

 private:
  static inline ScratchDir* dir_ = nullptr;
};

}  // namespace semap::testing
