#include "synth/sequence.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/json_fields.h"
#include "io/kitti.h"
#include "io/label_image.h"
#include "io/pfm.h"
#include "io/ply.h"
#include "synth/drive.h"
#include "synth/noise.h"
#include "synth/random.h"

namespace semap {
namespace {

constexpr char kSequence[] = "sequences/00";

void Require(bool ok, const std::string& what) {
  if (!ok) throw Error("synthetic sequence options: " + what);
}

std::string FrameName(int frame, const char* extension) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.%s", frame, extension);
  return name;
}

std::vector<Pose> LoadTrajectory(const SynthOptions& options) {
  std::vector<Pose> poses = ReadKittiPoses(*options.trajectory);
  if (poses.empty()) throw Error(*options.trajectory, "no poses in the trajectory file");
  return poses;
}

}  // namespace

synth::World BuildSynthWorld(const SynthOptions& options) {
  options.Check();
  const synth::WorldOptions world_options = options.EffectiveWorldOptions();
  const synth::DriveLayout layout = world_options.Layout();
  const auto drive = [&] {
    if (!options.trajectory) {
      return synth::GenerateDrive(options.frames, options.speed_mps / options.frame_rate_hz,
                                  options.seed, layout);
    }
    const std::vector<Pose> poses = LoadTrajectory(options);
    const int frames = std::min(options.frames, static_cast<int>(poses.size()));
    return synth::DriveAlongPoses(poses, frames, options.seed, layout);
  };
  synth::World world = synth::BuildWorld(world_options, drive());
  if (options.reverse) {
    // Turned about the camera's y axis (down) and moved one lane to its left, the opposite
    // lane's centre (the road's centre is half a lane to the camera's left).
    std::vector<Pose>& poses = world.world_from_cam;
    std::reverse(poses.begin(), poses.end());
    Pose turn = Pose::Identity();
    turn.linear() = Eigen::Vector3d(-1, 1, -1).asDiagonal();
    turn.translation() = Vec3(-world_options.lane_width_m, 0, 0);
    for (Pose& pose : poses) pose = pose * turn;
  }
  if (!options.edits.empty()) {
    synth::ApplySceneEdits(world, options.edits, {.any_class = true, .strict = false});
  }
  return world;
}

namespace {}  // namespace

nlohmann::json SynthOptions::ToJson() const {
  const SynthOptions& o = *this;
  const synth::WorldOptions& w = o.EffectiveWorldOptions();
  nlohmann::json j = {
      {"frames", o.frames},
      {"seed", o.seed},
      {"frame_rate_hz", o.frame_rate_hz},
      {"speed_mps", o.speed_mps},
      {"trajectory", o.trajectory ? nlohmann::json(o.trajectory->string()) : nlohmann::json()},
      {"moving_vehicles", o.moving_vehicles},
      {"reverse", o.reverse},
      {"sensor_noise_sigma", o.sensor_noise_sigma},
      {"exposure_changes", o.exposure_changes},
      {"width", o.width},
      {"height", o.height},
      {"fx", o.fx},
      {"fy", o.fx},
      {"cx", o.cx},
      {"cy", o.cy},
      {"baseline_m", o.baseline_m},
      {"camera_height_m", o.camera_height_m},
      {"png_compression", o.png_compression},
      {"world",
       {{"lane_width_m", w.lane_width_m},
        {"parking_width_m", w.parking_width_m},
        {"pavement_width_m", w.pavement_width_m},
        {"kerb_height_m", w.kerb_height_m},
        {"corridor_m", w.corridor_m},
        {"ground_cell_m", w.ground_cell_m},
        {"junction_spacing_m", w.junction_spacing_m},
        {"min_building_height_m", w.min_building_height_m},
        {"max_building_height_m", w.max_building_height_m},
        {"parked_car_density", w.parked_car_density},
        {"pedestrians_per_100m", w.pedestrians_per_100m},
        {"tree_density", w.tree_density},
        {"lamp_spacing_m", w.lamp_spacing_m},
        {"moving_vehicle_spacing_m", w.moving_vehicle_spacing_m}}},
      {"render",
       {{"max_distance_m", o.render.max_distance_m},
        {"near_m", o.render.near_m},
        {"chunk_m", o.render.chunk_m},
        {"samples_per_axis", o.render.samples_per_axis},
        {"shade_every_sample", o.render.shade_every_sample}}},
  };
  if (!o.edits.empty()) j["scene_edits"] = o.edits.ToJson();
  return j;
}

SynthOptions SynthOptions::FromJson(const nlohmann::json& j, const std::string& where) {
  // The keys and their JSON types are those ToJson writes for the defaults.
  const nlohmann::json schema = SynthOptions().ToJson();
  const auto check = [&](const nlohmann::json& part, const nlohmann::json& types,
                         const std::string& prefix) {
    if (!part.is_object()) throw Error(where + ": " + prefix + " must be an object");
    for (const auto& [key, value] : part.items()) {
      if (prefix.empty() && key == "scene_edits") continue;
      if (!types.contains(key)) throw Error(where + ": unknown option " + prefix + key);
      const nlohmann::json& type = types[key];
      const bool ok = key == "trajectory" ? value.is_null() || value.is_string()
                                          : (type.is_number() && value.is_number()) ||
                                                (type.is_boolean() && value.is_boolean()) ||
                                                (type.is_object() && value.is_object());
      if (!ok)
        throw Error(where + ": option " + prefix + key + " has the wrong type: " + value.dump());
    }
  };
  check(j, schema, "");
  if (j.contains("world")) check(j["world"], schema["world"], "world.");
  if (j.contains("render")) check(j["render"], schema["render"], "render.");
  SynthOptions o;
  const auto read = [](const nlohmann::json& part, const char* key, auto& field) {
    if (part.contains(key)) field = part[key].get<std::remove_reference_t<decltype(field)>>();
  };
  read(j, "frames", o.frames);
  read(j, "seed", o.seed);
  read(j, "frame_rate_hz", o.frame_rate_hz);
  read(j, "speed_mps", o.speed_mps);
  if (j.contains("trajectory") && j["trajectory"].is_string()) {
    o.trajectory = j["trajectory"].get<std::string>();
  }
  read(j, "moving_vehicles", o.moving_vehicles);
  read(j, "reverse", o.reverse);
  read(j, "sensor_noise_sigma", o.sensor_noise_sigma);
  read(j, "exposure_changes", o.exposure_changes);
  read(j, "width", o.width);
  read(j, "height", o.height);
  read(j, "fx", o.fx);
  read(j, "cx", o.cx);
  read(j, "cy", o.cy);
  read(j, "baseline_m", o.baseline_m);
  read(j, "camera_height_m", o.camera_height_m);
  read(j, "png_compression", o.png_compression);
  if (j.contains("world")) {
    const nlohmann::json& w = j["world"];
    read(w, "lane_width_m", o.world.lane_width_m);
    read(w, "parking_width_m", o.world.parking_width_m);
    read(w, "pavement_width_m", o.world.pavement_width_m);
    read(w, "kerb_height_m", o.world.kerb_height_m);
    read(w, "corridor_m", o.world.corridor_m);
    read(w, "ground_cell_m", o.world.ground_cell_m);
    read(w, "junction_spacing_m", o.world.junction_spacing_m);
    read(w, "min_building_height_m", o.world.min_building_height_m);
    read(w, "max_building_height_m", o.world.max_building_height_m);
    read(w, "parked_car_density", o.world.parked_car_density);
    read(w, "pedestrians_per_100m", o.world.pedestrians_per_100m);
    read(w, "tree_density", o.world.tree_density);
    read(w, "lamp_spacing_m", o.world.lamp_spacing_m);
    read(w, "moving_vehicle_spacing_m", o.world.moving_vehicle_spacing_m);
  }
  if (j.contains("render")) {
    const nlohmann::json& r = j["render"];
    read(r, "max_distance_m", o.render.max_distance_m);
    read(r, "near_m", o.render.near_m);
    read(r, "chunk_m", o.render.chunk_m);
    read(r, "samples_per_axis", o.render.samples_per_axis);
    read(r, "shade_every_sample", o.render.shade_every_sample);
  }
  if (j.contains("scene_edits")) {
    o.edits = SceneEdits::FromJson(j["scene_edits"], where + ": scene_edits");
  }
  if (j.contains("fy") && j["fy"] != j.value("fx", nlohmann::json(o.fx))) {
    throw Error(where + ": fy must equal fx (square pixels)");
  }
  return o;
}

SynthOptions SynthOptions::OfSequence(const std::filesystem::path& dir) {
  const std::filesystem::path manifest = dir / "synth.json";
  if (!std::filesystem::exists(manifest)) {
    throw Error(dir, "is not a synthetic sequence of `semap synth` (no synth.json)");
  }
  const nlohmann::json j = json::ReadFile(manifest);
  if (!json::Has(j, "format", "semap-synth") || !j.contains("options")) {
    throw Error(manifest, "is not a semap-synth manifest with \"options\"");
  }
  return FromJson(j["options"], manifest.string());
}

namespace {

/// Runs the jobs on the OpenMP threads; rethrows the first exception (in job order).
void RunParallel(const std::vector<std::function<void()>>& jobs) {
  std::vector<std::exception_ptr> errors(jobs.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (size_t i = 0; i < jobs.size(); ++i) {
    try {
      jobs[i]();
    } catch (...) {
      errors[i] = std::current_exception();
    }
  }
  for (const auto& error : errors) {
    if (error) std::rethrow_exception(error);
  }
}

}  // namespace

void SynthOptions::Check() const {
  Require(frames >= 1, "frames must be >= 1, got " + std::to_string(frames));
  Require(frame_rate_hz > 0 && frame_rate_hz <= 100,
          "frame_rate_hz must be in (0, 100], got " + std::to_string(frame_rate_hz));
  Require(speed_mps >= 0 && speed_mps <= 40,
          "speed_mps must be in [0, 40], got " + std::to_string(speed_mps));
  Require(sensor_noise_sigma >= 0 && sensor_noise_sigma <= 20,
          "sensor_noise_sigma must be in [0, 20] grey levels, got " +
              std::to_string(sensor_noise_sigma));
  Require(width >= 16 && width <= 8192 && height >= 16 && height <= 8192,
          "image size must be within [16, 8192] pixels, got " + std::to_string(width) + "x" +
              std::to_string(height));
  Require(std::isfinite(fx) && fx > 0, "fx must be a positive focal length in pixels");
  Require(std::isfinite(cx) && std::isfinite(cy), "cx and cy must be finite");
  Require(std::isfinite(baseline_m) && baseline_m > 0 && baseline_m <= 5,
          "baseline_m must be in (0, 5] m, got " + std::to_string(baseline_m));
  Require(png_compression >= 0 && png_compression <= 9,
          "png_compression must be in [0, 9], got " + std::to_string(png_compression));
  Require(
      render.max_distance_m > 10 && render.near_m > 0 && render.near_m < 2 && render.chunk_m >= 4,
      "render options need max_distance_m > 10, near_m in (0, 2) and chunk_m >= 4");
  Require(render.samples_per_axis >= 1 && render.samples_per_axis <= synth::kMaxSamplesPerAxis,
          "render.samples_per_axis must be in [1, " + std::to_string(synth::kMaxSamplesPerAxis) +
              "], got " + std::to_string(render.samples_per_axis));
  Require(!(reverse && moving_vehicles),
          "reverse drives in the opposite lane, where the moving vehicles drive");
  if (trajectory) {
    Require(!trajectory->empty(), "trajectory is an empty path");
    if (!std::filesystem::exists(*trajectory)) {
      throw Error(*trajectory, "trajectory file does not exist");
    }
  }
  EffectiveWorldOptions().Check();
}

void SynthOptions::ShrinkImages(double factor) {
  width = static_cast<int>(std::lround(width / factor));
  height = static_cast<int>(std::lround(height / factor));
  fx /= factor;
  cx /= factor;
  cy /= factor;
}

void SynthOptions::Resize(int new_width, int new_height) {
  if (new_width < 16 || new_width > 8192 || new_height < 16 || new_height > 8192) {
    throw Error("image size " + std::to_string(new_width) + "x" + std::to_string(new_height) +
                " is outside 16..8192 pixels");
  }
  const double sx = static_cast<double>(new_width) / width;
  const double sy = static_cast<double>(new_height) / height;
  fx *= sx;
  cx *= sx;
  cy *= sy;
  width = new_width;
  height = new_height;
}

PinholeCamera SynthOptions::Camera() const {
  PinholeCamera camera;
  camera.fx = camera.fy = fx;
  camera.cx = cx;
  camera.cy = cy;
  camera.width = width;
  camera.height = height;
  return camera;
}

StereoRig SynthOptions::Rig() const {
  StereoRig rig;
  rig.left = Camera();
  rig.baseline_m = baseline_m;
  return rig;
}

synth::WorldOptions SynthOptions::EffectiveWorldOptions() const {
  synth::WorldOptions w = world;
  w.seed = seed;
  w.camera_height_m = camera_height_m;
  w.moving_vehicles = moving_vehicles;
  return w;
}

std::string SynthSummary::BriefReport() const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  s << "synth: " << frames << " stereo frames, " << path_length_m << " m driven, " << world_faces
    << " world faces, " << seconds << " s";
  if (frames > 0) s << " (" << std::setprecision(3) << seconds / frames << " s/frame)";
  return s.str();
}

SynthSequence::SynthSequence(const SynthOptions& options)
    : options_(options),
      labels_(LabelSet::Load("road13")),
      world_(BuildSynthWorld(options)),
      renderer_(world_, options.render) {}

double SynthSequence::path_length_m() const { return PathLength(world_.world_from_cam); }

Pose SynthSequence::WorldFromLeft(int frame) const {
  SEMAP_CHECK(frame >= 0 && frame < num_frames()) << "frame " << frame;
  return world_.world_from_cam[frame];
}

Pose SynthSequence::WorldFromRight(int frame) const {
  return WorldFromLeft(frame) * options_.Rig().left_from_right();
}

SynthSequence::StereoFrame SynthSequence::Render(int frame, bool right_ground_truth) const {
  const PinholeCamera camera = options_.Camera();
  synth::ViewSettings settings;
  settings.time_s = TimeOf(frame);
  settings.noise_sigma = options_.sensor_noise_sigma;
  if (options_.exposure_changes) {
    // A smooth gain over time, common to both cameras.
    settings.exposure_gain =
        1.0 + 0.25 * synth::ValueNoise(frame / 15.0, 0.5, static_cast<uint32_t>(options_.seed));
  }
  const uint64_t frame_key = synth::HashCombine(options_.seed, static_cast<uint64_t>(frame));
  StereoFrame views;
  settings.noise_key = synth::HashCombine(frame_key, 0);
  views.left = renderer_.Render(camera, WorldFromLeft(frame), settings);
  settings.noise_key = synth::HashCombine(frame_key, 1);
  settings.ground_truth = right_ground_truth;
  views.right = renderer_.Render(camera, WorldFromRight(frame), settings);
  return views;
}

void SynthSequence::WriteFrame(int frame, const StereoFrame& views,
                               const std::filesystem::path& sequence_dir) const {
  const std::string png = FrameName(frame, "png");
  const int level = options_.png_compression;
  RunParallel({
      [&] { WriteImage(sequence_dir / "image_2" / png, views.left.color, level); },
      [&] { WriteImage(sequence_dir / "image_3" / png, views.right.color, level); },
      [&] { WriteImage(sequence_dir / "gt_labels" / png, views.left.labels, level); },
      [&] {
        WriteImage(sequence_dir / "gt_labels_color" / png,
                   ColorizeLabels(views.left.labels, labels_), level);
      },
      [&] { WriteImage(sequence_dir / "gt_instances" / png, views.left.instances, level); },
      [&] { WritePfm(sequence_dir / "gt_depth" / FrameName(frame, "pfm"), views.left.depth); },
  });
}

void SynthSequence::WriteStatic(const std::filesystem::path& out_dir) const {
  const std::filesystem::path sequence_dir = out_dir / kSequence;
  for (const char* sub :
       {"image_2", "image_3", "gt_labels", "gt_labels_color", "gt_instances", "gt_depth"}) {
    EnsureWritableDir(sequence_dir / sub);
  }
  const double fx = options_.fx;
  Mat34 p_left = Mat34::Zero();
  p_left.leftCols<3>() = options_.Camera().K();
  Mat34 p_right = p_left;
  p_right(0, 3) = -fx * options_.baseline_m;
  KittiCalib calib;
  calib.projections = {{"P0", p_left}, {"P1", p_right}, {"P2", p_left}, {"P3", p_right}};
  Mat34 velo_to_cam;  // velodyne x forward, y left, z up; 8 cm above and 27 cm behind cam0
  velo_to_cam << 0, -1, 0, 0, 0, 0, -1, -0.08, 1, 0, 0, -0.27;
  calib.velo_to_cam = velo_to_cam;
  WriteKittiCalib(sequence_dir / "calib.txt", calib);
  std::vector<double> times;
  for (int i = 0; i < num_frames(); ++i) times.push_back(TimeOf(i));
  WriteKittiTimes(sequence_dir / "times.txt", times);
  WriteKittiPoses(out_dir / "poses" / "00.txt", world_.world_from_cam);
  WritePly(out_dir / "world" / "world_mesh.ply", world_.SceneMesh());

  nlohmann::json instances = nlohmann::json::array();
  const std::set<uint32_t> deleted(world_.deleted.begin(), world_.deleted.end());
  for (const synth::InstanceInfo& info : world_.instances) {
    nlohmann::json entry = {{"id", info.id},
                            {"class", labels_.at(info.label).name},
                            {"kind", info.kind},
                            {"moving", info.kind == "moving_car"}};
    if (deleted.count(info.id)) entry["deleted"] = true;  // by a scene edit; the id stays taken
    instances.push_back(std::move(entry));
  }
  const nlohmann::json doc = {{"format", "semap-synth-instances"},
                              {"version", 1},
                              {"label_set", "road13"},
                              {"instances", instances}};
  WriteTextFileAtomically(out_dir / "world" / "instances.json", doc.dump(1) + "\n");
}

void SynthSequence::WriteManifest(const std::filesystem::path& out_dir) const {
  const nlohmann::json doc = {{"format", "semap-synth"},
                              {"version", 1},
                              {"seed", options_.seed},
                              {"options", options_.ToJson()},
                              {"label_set", "road13"},
                              {"frames", num_frames()},
                              {"sequence", kSequence},
                              {"world_mesh", "world/world_mesh.ply"},
                              {"instances", "world/instances.json"}};
  WriteTextFileAtomically(out_dir / "synth.json", doc.dump(1) + "\n");
}

SynthSummary WriteSynthSequence(const SynthOptions& options, const std::filesystem::path& out_dir,
                                Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  const SynthSequence sequence(options);  // bad options or edits: nothing written
  EnsureWritableDir(out_dir);
  sequence.WriteStatic(out_dir);
  const std::filesystem::path sequence_dir = out_dir / kSequence;
  progress.BeginStage("synth", sequence.num_frames());
  for (int frame = 0; frame < sequence.num_frames(); ++frame) {
    sequence.WriteFrame(frame, sequence.Render(frame), sequence_dir);
    progress.Advance();
  }
  progress.EndStage();
  sequence.WriteManifest(out_dir);

  SynthSummary summary;
  summary.frames = sequence.num_frames();
  summary.path_length_m = sequence.path_length_m();
  summary.world_faces = sequence.world().SceneMesh().num_faces();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

synth::SceneEditReport CheckSceneEdits(const SynthOptions& base, const SceneEdits& edits,
                                       const synth::SceneEditOptions& options) {
  synth::World world = BuildSynthWorld(base);
  return synth::ApplySceneEdits(world, edits, options);
}

bool SynthSequenceIsCurrent(const std::filesystem::path& dir, const SynthOptions& options) {
  const std::filesystem::path manifest = dir / "synth.json";
  if (!std::filesystem::exists(manifest)) return false;
  const auto j = nlohmann::json::parse(ReadFileBytes(manifest), nullptr, false);
  return j.is_object() && j.value("options", nlohmann::json()) == options.ToJson();
}

}  // namespace semap
