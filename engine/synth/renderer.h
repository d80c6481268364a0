#pragma once
// Headless CPU renderer of the synthetic world: a perspective-correct z-buffer rasteriser with
// near-plane clipping and frustum + distance culling over a grid of chunks, then a deferred
// shading pass per pixel. Gives colour, class labels, instance ids and depth of one view.
//
// Anti-aliasing: the colour approximates the integral of the light over the pixel area, as a
// real sensor's does. The rasteriser resolves visibility at s x s samples per pixel (sheared
// grid, see RenderOptions::samples_per_axis) plus the pixel centre. By default each surface
// seen in a pixel is shaded once, with its texture band-limited to the pixel footprint (the
// procedural textures are analytically box-filtered over it), and weighted by the fraction of
// the samples it covers (box filter), so geometry edges are resolved to 1/s^2 pixel. The
// ground truth (labels, instances, depth) is that of the pixel centre, exact per pixel.

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "core/camera.h"
#include "core/pose.h"
#include "synth/shading.h"
#include "synth/world.h"

namespace semap::synth {

/// Upper bound of RenderOptions::samples_per_axis.
inline constexpr int kMaxSamplesPerAxis = 4;

struct RenderOptions {
  double max_distance_m = 300;  ///< chunks farther than this from the camera are not drawn
  double near_m = 0.25;         ///< near clipping plane, metres along the optical axis
  double chunk_m = 32;          ///< side of the square culling chunks of the static world
  /// Visibility samples per pixel along each axis, [1, kMaxSamplesPerAxis]: s x s samples
  /// on a sheared grid (s^2 distinct rows and columns; the rotated grid for s = 2), box
  /// filtered. 1: one sample at the pixel centre (aliased geometry edges). Cost at the KITTI
  /// size: about 1.6x the render time of 1 for s = 2.
  int samples_per_axis = 2;
  /// Shade every sample (supersampling, textures band-limited to the sample spacing 1/s
  /// pixel) instead of each surface once per pixel. Resolves texture the pixel footprint
  /// filters only approximately (foreshortened road), at about 3.5x the cost for s = 2.
  bool shade_every_sample = false;
  Lighting lighting;
};

/// What to render for one view.
struct ViewSettings {
  double time_s = 0;           ///< positions the moving vehicles
  bool ground_truth = true;    ///< also labels, instances and depth (else colour only)
  double noise_sigma = 0;      ///< sensor noise standard deviation in 8-bit grey levels
  uint64_t noise_key = 0;      ///< seeds the noise; use a distinct key per frame and camera
  double exposure_gain = 1.0;  ///< multiplies the colour before noise and quantisation
};

struct RenderedView {
  cv::Mat color;      ///< CV_8UC3, BGR
  cv::Mat labels;     ///< CV_8UC1 class ids; the sky label where nothing is hit
  cv::Mat instances;  ///< CV_16UC1 instance ids; 0 for stuff and sky
  cv::Mat depth;      ///< CV_32FC1 metres along the optical axis; 0 for sky
};

/// Renders views of a World. Keeps a reference to the world, which must outlive it. Render is
/// const and may be called from several threads; it runs in parallel with OpenMP itself and
/// its output does not depend on the number of threads.
class Renderer {
 public:
  explicit Renderer(const World& world, RenderOptions options = {});

  /// The view of `camera` placed at `world_from_cam` (camera frame x right, y down, z forward).
  /// Throws semap::Error when the camera is unusable.
  RenderedView Render(const PinholeCamera& camera, const Pose& world_from_cam,
                      const ViewSettings& settings) const;

  size_t num_chunks() const { return chunks_.size(); }

 private:
  struct Chunk {
    int model = 0;  ///< 0: static world, 1..M: moving vehicle k - 1, then the placed objects
    Eigen::Vector3d lo, hi;  ///< bounding box in the model frame
    std::vector<uint32_t> faces;
  };
  struct Primitive;
  int num_models() const;
  const Model& ModelAt(int model) const;

  const World& world_;
  RenderOptions options_;
  std::vector<Chunk> chunks_;
  std::vector<std::vector<Eigen::Vector3f>> face_normals_;  ///< per model, model frame
};

}  // namespace semap::synth
