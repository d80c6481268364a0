#pragma once
// The z-buffer rasteriser of the renderer: near-plane and guard-band clipping in the camera
// frame, then exact fixed-point edge functions with a top-left fill rule, so that triangles
// sharing an edge leave neither cracks nor double-covered pixels. Internal to synth.

#include <array>
#include <cstdint>
#include <vector>

#include "core/camera.h"

namespace semap::synth {

/// Fixed-point steps per pixel of screen coordinates and sample offsets.
inline constexpr int64_t kSubpixel = 256;

/// A sample position relative to the pixel centre, in 1/kSubpixel pixel units.
struct SampleOffset {
  int32_t x = 0, y = 0;
};

/// A projected triangle ready for scan conversion. Vertices are in 1/256 pixel units with
/// pixel centres at integer pixel coordinates; the triangle is counter-clockwise in the
/// image (positive edge functions inside).
struct ScreenTriangle {
  std::array<int64_t, 3> x{}, y{};
  /// Bounds of the pixels with a sample that may fall inside, clamped to the image.
  int x_min = 0, x_max = 0, y_min = 0, y_max = 0;
  float inv_z_u = 0, inv_z_v = 0, inv_z_0 = 0;  ///< 1/z = inv_z_u u + inv_z_v v + inv_z_0
  int32_t primitive = 0;
};

/// The plane n . p = d of a face in the camera frame (d < 0 for faces seen from the front).
struct CameraPlane {
  Vec3 normal{0, 0, 0};
  double d = 0;
};

/// Clips the camera-frame triangle against z >= near_m and a guard band around the image,
/// projects it and appends the resulting triangles (none, one or a fan) to `out`. Samples lie
/// within `sample_radius` (1/kSubpixel pixel units, per axis) of their pixel centre.
void ClipAndProject(const std::array<Vec3, 3>& triangle_in_cam, const CameraPlane& plane,
                    const PinholeCamera& camera, double near_m, int32_t primitive,
                    int32_t sample_radius, std::vector<ScreenTriangle>* out);

/// Scan-converts `triangles[ids[k]]` in order into image rows [row_begin, row_end) at every
/// sample of `samples`: a sample takes the primitive of the nearest triangle (largest 1/z; the
/// first drawn on ties). `inv_z` and `primitive` hold samples.size() values per pixel, pixels
/// row-major over width x height; sample k of pixel (x, y) is at (y * width + x) * size + k.
void RasterizeRows(const std::vector<ScreenTriangle>& triangles, const std::vector<int>& ids,
                   const std::vector<SampleOffset>& samples, int row_begin, int row_end, int width,
                   float* inv_z, int32_t* primitive);

}  // namespace semap::synth
