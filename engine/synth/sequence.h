#pragma once
// Synthetic stereo sequences with exact ground truth, written in the KITTI odometry layout plus
// ground-truth folders (docs: the "semap-synth" format below). The default demo data.
//
//   out_dir/synth.json                  {"format":"semap-synth","version":1,...}
//   out_dir/sequences/00/calib.txt      P0=P2=K[I|0], P1=P3=K[I|(-fx b,0,0)], Tr
//   out_dir/sequences/00/times.txt
//   out_dir/sequences/00/image_2/%06d.png, image_3/%06d.png   left / right colour (BGR)
//   out_dir/sequences/00/gt_labels/%06d.png        CV_8UC1 road13 ids
//   out_dir/sequences/00/gt_labels_color/%06d.png  road13 palette colours
//   out_dir/sequences/00/gt_instances/%06d.png     CV_16UC1 instance ids (0 = none)
//   out_dir/sequences/00/gt_depth/%06d.pfm         float metres along the optical axis, 0 = sky
//   out_dir/poses/00.txt                           world_from_cam of the left camera
//   out_dir/world/world_mesh.ply                   static world with per-face label + instance
//   out_dir/world/instances.json                   instance id -> class name, kind

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/camera.h"
#include "core/label_set.h"
#include "core/progress.h"
#include "synth/renderer.h"
#include "synth/scene_edit.h"
#include "synth/world.h"

namespace semap {

struct SynthOptions {
  int frames = 100;           ///< >= 1; with a trajectory at most its number of poses
  uint64_t seed = 1;          ///< same seed and options give byte-identical output
  double frame_rate_hz = 10;  ///< (0, 100]
  double speed_mps = 8;       ///< generated drive: metres per second, [0, 40]
  /// KITTI poses file (world_from_cam per line) to drive along instead of a generated course;
  /// the written poses reproduce it.
  std::optional<std::filesystem::path> trajectory;
  bool moving_vehicles = false;  ///< traffic in the opposite lane
  /// The drive back: the same world (seed, course and layout: same options otherwise), driven
  /// from its last frame to its first in the opposite lane. Its poses are in the forward drive's
  /// world frame, so the two are one map area (docs/scale.md). Not with moving_vehicles.
  bool reverse = false;
  double sensor_noise_sigma = 1.0;      ///< Gaussian-like sensor noise, 8-bit grey levels, [0, 20]
  bool exposure_changes = false;        ///< smooth per-frame gain changes of up to +-25 %
  int width = 1241, height = 376;       ///< image size in pixels, [16, 8192]
  double fx = 718.856;                  ///< focal length in pixels (fy = fx)
  double cx = 607.1928, cy = 185.2157;  ///< principal point in pixels
  double baseline_m = 0.54;             ///< right camera this far along the left camera's +x
  double camera_height_m = 1.65;        ///< left camera above the road
  int png_compression = 1;              ///< 0 (fast) .. 9 (small)
  /// Layout and density. Its seed, camera_height_m and moving_vehicles are taken from the
  /// fields above.
  synth::WorldOptions world;
  synth::RenderOptions render;
  /// Applied to the world after it is built (synth/scene_edit.h; already checked by `semap
  /// edit-scene`, so replayed with any_class). In synth.json only when not empty.
  SceneEdits edits;

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  /// Shrinks the images by `factor` (> 1), with the intrinsics, keeping the field of view: a
  /// quicker world for tests and previews.
  void ShrinkImages(double factor);
  /// Images of `new_width` x `new_height` showing the same view: fx and cx scale with the
  /// width, cy with the height (fy = fx, so another aspect ratio changes the vertical field of
  /// view). Throws semap::Error for a size outside [16, 8192].
  void Resize(int new_width, int new_height);
  /// The left camera (both cameras share intrinsics).
  PinholeCamera Camera() const;
  StereoRig Rig() const;
  synth::WorldOptions EffectiveWorldOptions() const;
  /// Every option as written to synth.json; equal JSON means an identical sequence.
  nlohmann::json ToJson() const;
  /// The options ToJson wrote (a key left out keeps its default). Throws semap::Error naming
  /// `where` and the key for an unknown key or a value of the wrong type.
  static SynthOptions FromJson(const nlohmann::json& j, const std::string& where);
  /// The options a sequence was written with: its synth.json's. Throws semap::Error naming the
  /// file when `dir` holds no synthetic sequence or its manifest is malformed.
  static SynthOptions OfSequence(const std::filesystem::path& dir);
};

struct SynthSummary {
  int frames = 0;
  double path_length_m = 0;  ///< distance driven by the left camera
  size_t world_faces = 0;    ///< faces of the static world mesh
  double seconds = 0;        ///< wall time of the whole run
  std::string BriefReport() const;
};

/// A synthetic sequence as a frame source: builds the world once (at construction), renders
/// any frame on demand. Immutable; Render may be called from several threads.
class SynthSequence {
 public:
  /// Throws semap::Error on bad options or an unreadable trajectory.
  explicit SynthSequence(const SynthOptions& options);
  SynthSequence(const SynthSequence&) = delete;  // the renderer refers to the world
  SynthSequence& operator=(const SynthSequence&) = delete;

  struct StereoFrame {
    synth::RenderedView left;   ///< colour and ground truth
    synth::RenderedView right;  ///< colour (and ground truth if asked for)
  };

  const SynthOptions& options() const { return options_; }
  int num_frames() const { return static_cast<int>(world_.world_from_cam.size()); }
  const synth::World& world() const { return world_; }
  double path_length_m() const;
  double TimeOf(int frame) const { return frame / options_.frame_rate_hz; }
  Pose WorldFromLeft(int frame) const;
  Pose WorldFromRight(int frame) const;

  StereoFrame Render(int frame, bool right_ground_truth = false) const;
  /// Writes the per-frame files of `frame` into `sequence_dir` (sequences/00), atomically.
  void WriteFrame(int frame, const StereoFrame& views,
                  const std::filesystem::path& sequence_dir) const;
  /// Writes calib.txt, times.txt, poses, the world mesh and instances (all but the frames and
  /// synth.json).
  void WriteStatic(const std::filesystem::path& out_dir) const;
  /// Writes synth.json, the marker of a complete sequence.
  void WriteManifest(const std::filesystem::path& out_dir) const;

 private:
  SynthOptions options_;
  LabelSet labels_;
  synth::World world_;
  synth::Renderer renderer_;
};

/// The world of a sequence with `options`, its edits applied (what SynthSequence renders).
synth::World BuildSynthWorld(const SynthOptions& options);

/// Builds and writes a whole sequence into `out_dir` (see the layout above). Reports stage
/// "synth" with one unit per frame; throws semap::Cancelled when cancelled (files written so
/// far stay, synth.json is written last) and semap::Error on bad options or write failures.
SynthSummary WriteSynthSequence(const SynthOptions& options, const std::filesystem::path& out_dir,
                                Progress& progress);

/// Checks `edits` on the world of `base` (its own edits applied first): what `semap edit-scene`
/// runs before writing anything. Throws semap::Error naming the edit's index within `edits`.
synth::SceneEditReport CheckSceneEdits(const SynthOptions& base, const SceneEdits& edits,
                                       const synth::SceneEditOptions& options);

/// Whether `dir` holds a complete sequence written with exactly `options` (its synth.json's
/// options equal options.ToJson()), so that it can be reused instead of written again.
bool SynthSequenceIsCurrent(const std::filesystem::path& dir, const SynthOptions& options);

}  // namespace semap
