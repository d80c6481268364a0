#include "io/project.h"

#include <chrono>
#include <cstdio>
#include <ctime>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/dataset.h"
#include "io/json_fields.h"
#include "io/kitti.h"

namespace semap {
namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

std::string FrameFile(int frame, const char* extension) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d%s", frame, extension);
  return name;
}

}  // namespace

fs::path ProjectLayout::BadFrames() const {
  return StageDir(stage_names::kCheck) / project_files::kBadFrames;
}
fs::path ProjectLayout::DepthMap(int frame) const { return DepthDir() / FrameFile(frame, ".pfm"); }
fs::path ProjectLayout::OdometryPoses() const {
  return StageDir(stage_names::kOdometry) / project_files::kPoses;
}
fs::path ProjectLayout::FusionMesh() const {
  return StageDir(stage_names::kFusion) / project_files::kMesh;
}
fs::path ProjectLayout::FusionTiles() const {
  return StageDir(stage_names::kFusion) / project_files::kTiles;
}
fs::path ProjectLayout::OctoMap() const {
  return StageDir(stage_names::kOctree) / project_files::kOctoMap;
}
fs::path ProjectLayout::SemanticOctree() const {
  return StageDir(stage_names::kOctree) / project_files::kSemanticOctree;
}
fs::path ProjectLayout::LabelledMesh() const {
  return StageDir(stage_names::kSemantic3d) / project_files::kLabelledMesh;
}
fs::path ProjectLayout::GroundMapJson() const { return GroundMapDir() / project_files::kGroundMap; }
fs::path ProjectLayout::GroundMapVotes() const { return GroundMapDir() / project_files::kTiles; }

fs::path ProjectLayout::AnnotationLabelsDir() const { return AnnotationsDir() / "labels"; }
fs::path ProjectLayout::AnnotationLabels(const std::string& stem) const {
  return AnnotationLabelsDir() / (stem + ".png");
}
fs::path ProjectLayout::AnnotationInstances(const std::string& stem) const {
  return AnnotationsDir() / "instances" / (stem + ".png");
}
fs::path ProjectLayout::AnnotationStatus() const { return AnnotationsDir() / "status.json"; }
fs::path ProjectLayout::AnnotationMesh() const { return AnnotationsDir() / "mesh_labels.ply"; }
fs::path ProjectLayout::EditedMesh() const {
  return StageDir(stage_names::kSceneEdits) / "labelled_mesh.ply";
}
fs::path ProjectLayout::EditedMeshEdits() const {
  return StageDir(stage_names::kSceneEdits) / "edits.json";
}
fs::path ProjectLayout::EditedMeshReport() const {
  return StageDir(stage_names::kSceneEdits) / "report.json";
}
fs::path ProjectLayout::EditedDataset() const {
  return StageDir(stage_names::kSceneEdits) / "dataset";
}
fs::path ProjectLayout::EditedExport() const {
  return StageDir(stage_names::kSceneEdits) / "export";
}
fs::path ProjectLayout::AnnotationMeshJournal() const {
  return AnnotationsDir() / "mesh_journal.jsonl";
}
fs::path ProjectLayout::AnnotationJournal(const std::string& stem) const {
  return AnnotationsDir() / "journal" / (stem + ".jsonl");
}

std::string ProjectLayout::Relative(const fs::path& path) const {
  const std::string relative = path.lexically_relative(dir_).generic_string();
  const std::string staging = std::string(kStaging) + "/";
  return relative.starts_with(staging) ? relative.substr(staging.size()) : relative;
}

bool Project::Exists(const fs::path& dir) { return fs::exists(ProjectLayout(dir).Manifest()); }

Project Project::OpenOrCreate(const fs::path& dir) {
  if (Exists(dir)) return Open(dir);
  EnsureWritableDir(dir);
  Project project;
  project.layout_ = ProjectLayout(dir);
  return project;
}

Project Project::Open(const fs::path& dir) {
  const fs::path path = ProjectLayout(dir).Manifest();
  const Json j = json::ReadFile(path);
  if (!json::Has(j, "format", "semap-project")) {
    throw Error(path, "not a Semap project manifest");
  }
  if (!json::Has(j, "version", kVersion)) {
    throw Error(path, "project version " + (j.contains("version") ? j["version"].dump() : "none") +
                          " is not supported (this Semap reads version " +
                          std::to_string(kVersion) + ")");
  }
  // The free-form parts must still be objects: a stage or the viewer indexes into them.
  const auto object = [&](const char* key) {
    if (!j.contains(key)) return Json::object();
    if (!j[key].is_object()) {
      throw Error(path, std::string("\"") + key + "\" must be an object, got " +
                            json::Reader::TypeName(j[key]));
    }
    return j[key];
  };
  Project project;
  project.layout_ = ProjectLayout(dir);
  project.dataset_ = object("dataset");
  project.report_ = object("report");
  const Json stages = object("stages");
  for (const auto& [name, stage] : stages.items()) {
    project.stages_[name] = json::Read<StageRecord>(stage, path.string() + ": stages." + name);
  }
  return project;
}

fs::path Project::StageDir(const std::string& stage) const {
  fs::path dir = layout_.StageDir(stage);
  EnsureWritableDir(dir);
  return dir;
}

const StageRecord* Project::FindStage(const std::string& stage) const {
  auto it = stages_.find(stage);
  return it == stages_.end() ? nullptr : &it->second;
}

void Project::RecordStage(const std::string& stage, StageRecord record) {
  stages_[stage] = std::move(record);
}

void Project::RemoveLeftovers() const {
  std::error_code ec;
  fs::remove_all(layout_.dir() / ProjectLayout::kStaging, ec);
  if (ec) throw Error(layout_.dir() / ProjectLayout::kStaging, "cannot remove: " + ec.message());
  const fs::path annotations = layout_.AnnotationsDir();
  std::vector<fs::path> stale;
  for (auto it = fs::recursive_directory_iterator(layout_.dir(), ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    if (it->path() == annotations) {
      it.disable_recursion_pending();
    } else if (IsAtomicTempFile(it->path()) && it->is_regular_file(ec)) {
      stale.push_back(it->path());
    }
  }
  for (const fs::path& path : stale) fs::remove(path, ec);
}

void Project::BeginStage(const std::string& stage) {
  SEMAP_CHECK(layout_.staged_.empty()) << "stage " << layout_.staged_ << " is still running";
  const fs::path staging = layout_.StagingDir(stage);
  std::error_code ec;
  fs::remove_all(staging, ec);
  if (ec) throw Error(staging, "cannot remove the leftovers of an earlier run: " + ec.message());
  layout_.staged_ = stage;
}

void Project::CommitStage(const std::string& stage, StageRecord record) {
  SEMAP_CHECK(layout_.staged_ == stage) << stage << " is not the stage running";
  layout_.staged_.clear();
  const fs::path staging = layout_.StagingDir(stage), target = layout_.StageDir(stage);
  const fs::path old = layout_.StagingDir(stage + ".old");
  std::error_code ec;
  fs::remove_all(old, ec);
  if (fs::exists(target)) fs::rename(target, old, ec);
  if (ec) throw Error(target, "cannot move the previous outputs aside: " + ec.message());
  if (fs::exists(staging)) fs::rename(staging, target, ec);
  if (ec) {
    fs::rename(old, target);  // put the previous outputs back
    throw Error(target, "cannot put the new outputs in place: " + ec.message());
  }
  RecordStage(stage, std::move(record));
  fs::remove_all(old, ec);                                  // a leftover goes with the next commit
  fs::remove(layout_.dir() / ProjectLayout::kStaging, ec);  // only when empty
}

void Project::AbortStage() {
  if (layout_.staged_.empty()) return;
  std::error_code ec;
  fs::remove_all(layout_.StagingDir(layout_.staged_), ec);
  fs::remove(layout_.dir() / ProjectLayout::kStaging, ec);  // only when empty
  layout_.staged_.clear();
}

void Project::Save() const {
  Json stages = Json::object();
  for (const auto& [name, r] : stages_) stages[name] = json::Write(r);
  const Json j = {{"format", "semap-project"},
                  {"version", kVersion},
                  {"dataset", dataset_},
                  {"stages", stages},
                  {"report", report_}};
  WriteTextFileAtomically(manifest_path(), j.dump(2) + "\n");
}

std::string UtcTimestamp() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buffer;
}

std::vector<Pose> PoseSource::Resolve(const Project* project, const Dataset* dataset,
                                      std::string* described) const {
  auto from_dataset = [&](const std::string& why) {
    if (dataset == nullptr) throw Error("no dataset to take poses from (" + why + ")");
    if (!dataset->has_poses()) throw Error(dataset->root(), "has no poses (" + why + ")");
    if (described != nullptr) *described = "dataset";
    return dataset->poses();
  };
  auto from_odometry = [&] {
    if (project == nullptr || !project->Has(stage_names::kOdometry)) {
      throw Error(project != nullptr ? project->dir() : fs::path("the dataset"),
                  "has no odometry output; run the odometry stage first");
    }
    if (described != nullptr) *described = "odometry";
    return ReadKittiPoses(project->layout().OdometryPoses());
  };
  if (spec == "dataset") return from_dataset("poses: dataset");
  if (spec == "odometry") return from_odometry();
  if (spec != "project") {
    if (described != nullptr) *described = spec;
    return ReadKittiPoses(spec);
  }
  if (project != nullptr) {
    for (const auto& [name, record] : project->stages()) {
      const auto given = record.options.find(ProjectLayout::kGivenPosesKey);
      if (given != record.options.end() && given->is_boolean() && given->get<bool>()) {
        return from_dataset("stage " + name + " ran on the dataset's poses");
      }
    }
    if (project->Has(stage_names::kOdometry)) return from_odometry();
  }
  if (dataset != nullptr && dataset->has_poses()) return from_dataset("");
  throw Error(project != nullptr   ? project->dir()
              : dataset != nullptr ? dataset->root()
                                   : fs::path("."),
              "has no poses: no odometry output and no poses in the dataset; run the odometry "
              "stage or give a poses file");
}

}  // namespace semap
