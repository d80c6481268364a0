#pragma once
// A KITTI grey stereo sequence of 64x32 frames with no ground truth, for tests of what reads a
// dataset without looking at its pixels: frame i is uniform grey level i.

#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>

#include "io/image_io.h"
#include "testing.h"

namespace semap::testing {

inline std::filesystem::path WriteTinySequence(const std::filesystem::path& dir, int frames) {
  WriteFile(dir / "calib.txt",
            "P0: 500 0 32 0 0 500 16 0 0 0 1 0\nP1: 500 0 32 -250 0 500 16 0 0 0 1 0\n");
  for (int i = 0; i < frames; ++i) {
    char name[16];
    std::snprintf(name, sizeof(name), "%06d.png", i);
    WriteImage(dir / "image_0" / name, cv::Mat(32, 64, CV_8UC1, cv::Scalar(i)));
    WriteImage(dir / "image_1" / name, cv::Mat(32, 64, CV_8UC1, cv::Scalar(i)));
  }
  return dir;
}

}  // namespace semap::testing
