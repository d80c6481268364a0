#include "ui/workspace/workspace.h"

#include <QCoreApplication>
#include <QMetaObject>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <future>
#include <map>

#include "core/error.h"
#include "core/progress.h"
#include "io/frame_labels.h"
#include "io/image_io.h"
#include "io/ply.h"
#include "octree/semantic_octree.h"
#include "semantic3d/propagation.h"

namespace semap::ui {

struct Workspace::Job {
  std::string what;
  std::uint64_t serial = 0;
  std::shared_ptr<Progress> progress;
  std::thread thread;
  std::atomic<bool> finished{false};
};

Workspace::Workspace(QObject* parent)
    : QObject(parent), tool_(std::make_unique<InspectTool>(*this)) {}

Workspace::~Workspace() {
  // The session saves on its way out and says so: while every other member is still alive
  // (and annotation() already null for whoever listens).
  annotation_.reset();
  mesh_annotation_.reset();
  scene_edit_.reset();
  CancelLoads();
  prefetch_.reset();  // waits for the read
  for (const auto& job : jobs_) {
    if (job->thread.joinable()) job->thread.join();
  }
}

bool Workspace::loading() const {
  return std::any_of(jobs_.begin(), jobs_.end(), [](const auto& job) { return !job->finished; });
}

void Workspace::CancelLoads() {
  for (const auto& job : jobs_) job->progress->Cancel();
}

void Workspace::ReapJobs() {
  for (auto it = jobs_.begin(); it != jobs_.end();) {
    if ((*it)->finished) {
      if ((*it)->thread.joinable()) (*it)->thread.join();
      it = jobs_.erase(it);
    } else {
      ++it;
    }
  }
}

template <class Result>
void Workspace::RunJob(const std::string& what, std::function<Result(Progress&)> work,
                       std::function<void(Result)> done) {
  // A newer load of the same layer replaces the one in flight.
  for (const auto& job : jobs_) {
    if (job->what == what) job->progress->Cancel();
  }
  const auto start = std::chrono::steady_clock::now();
  auto seconds = [start] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  if (synchronous_) {
    Result result = work(NullProgress());
    load_seconds_[what] = seconds();
    done(std::move(result));
    return;
  }
  auto job = std::make_shared<Job>();
  job->what = what;
  job->serial = ++job_serial_;
  const QString name = QString::fromStdString(what);
  job->progress = std::make_shared<Progress>([this, name](const ProgressEvent& e) {
    emit LoadProgress(name, e.done, e.total);  // queued to the receivers' thread
  });
  Job* raw = job.get();
  job->thread =
      std::thread([this, raw, name, what, seconds, work = std::move(work), done = std::move(done)] {
        auto result = std::make_shared<std::optional<Result>>();
        QString error;
        double took = 0;
        try {
          result->emplace(work(*raw->progress));
          took = seconds();
        } catch (const Cancelled&) {
          error = "cancelled";
        } catch (const std::exception& e) {  // Error, InternalError, bad_alloc: all reported
          error = QString::fromStdString(e.what());
        }
        QMetaObject::invokeMethod(
            this,
            [this, raw, name, what, took, result, error, done] {
              raw->finished = true;
              const bool replaced = raw->progress->cancelled();
              if (!replaced && result->has_value()) {
                load_seconds_[what] = took;
                done(std::move(**result));
              }
              emit LoadFinished(name, replaced && error.isEmpty() ? QString("cancelled") : error);
              ReapJobs();
            },
            Qt::QueuedConnection);
      });
  jobs_.push_back(std::move(job));
}

void Workspace::Open(const std::filesystem::path& path) {
  SceneModel model = SceneModel::Open(path);  // throws; the previous state stays
  const bool same = model_ && model_->source() == model.source();
  CancelLoads();
  prefetch_.reset();  // it reads the old model: wait for it before replacing the model
  model_ = std::move(model);
  commands_.Clear();
  if (!same) CloseMeshAnnotation();  // another project: its mesh labels are saved and closed
  if (!same && scene_edit_) {        // its edits are saved with every change
    scene_edit_.reset();
    SetTool(std::make_unique<InspectTool>(*this));
    emit SceneEditChanged();
  }
  if (!same) {
    view_.mesh.clear();
    frame_index_ = 0;
    mesh_.reset();
    markers_.clear();
  }
  octree_.reset();
  octree_path_.clear();
  voxels_ = VoxelSet();
  LoadGroundMap();
  LoadMesh();
  LoadOctree();
  SetFrame(frame_index_);
  emit Opened();
}

void Workspace::Reload() {
  if (model_) Open(model_->source());
}

void Workspace::SetView(const ViewState& view) {
  const ViewState old = view_;
  view_ = view;
  const bool mesh_shown = view_.visible(SceneLayer::kMesh);
  if (model_ && mesh_shown &&
      (old.mesh != view_.mesh || old.coloring != view_.coloring || mesh_ == nullptr ||
       !old.visible(SceneLayer::kMesh))) {
    LoadMesh();
  }
  if (model_ && old.visible(SceneLayer::kPoints) != view_.visible(SceneLayer::kPoints)) {
    UpdateScan();
  }
  if (model_ && view_.visible(SceneLayer::kOctree)) {
    if (octree_ == nullptr) {
      LoadOctree();
    } else if (old.octree.max_level != view_.octree.max_level ||
               old.octree.show_free != view_.octree.show_free ||
               old.octree.max_voxels != view_.octree.max_voxels ||
               old.octree_by_confidence != view_.octree_by_confidence) {
      UpdateVoxels();
    }
  }
  emit ViewChanged();
}

void Workspace::SetLayerVisible(SceneLayer layer, bool visible) {
  ViewState view = view_;
  view.set_visible(layer, visible);
  SetView(view);
}

void Workspace::LoadMesh() {
  // While labelling in 3D the layer is the session's mesh.
  if (!model_ || !view_.visible(SceneLayer::kMesh) || mesh_annotation_ || scene_edit_) return;
  std::optional<size_t> index;
  try {
    index = ChooseMesh(*model_, view_.mesh, view_.coloring);
  } catch (const Error& e) {
    if (synchronous_) throw;
    emit LoadFinished("mesh", QString::fromStdString(e.what()));
    return;
  }
  if (!index) {
    mesh_.reset();
    emit MeshChanged();
    return;
  }
  const MeshSource source = model_->meshes()[*index];
  // Recolouring the mesh already loaded does not read it again.
  std::shared_ptr<const TriangleMesh> loaded;
  if (mesh_ && mesh_->name == source.name) loaded = mesh_->mesh;
  const MeshColoring requested = view_.coloring;
  const LabelSet labels = model_->labels();
  RunJob<std::shared_ptr<const MeshLayer>>(
      "mesh",
      [source, loaded, requested, labels](Progress&) {
        auto layer = std::make_shared<MeshLayer>();
        layer->name = source.name;
        layer->mesh = loaded ? loaded : std::make_shared<TriangleMesh>(ReadPlyMesh(source.path));
        const TriangleMesh& mesh = *layer->mesh;
        layer->coloring = BestColoring(mesh, requested, mesh.face_quality);
        if (layer->coloring != requested && !mesh.faces.empty()) layer->unavailable = requested;
        layer->colors = ColorMesh(mesh, layer->coloring, labels, mesh.face_quality);
        return std::shared_ptr<const MeshLayer>(std::move(layer));
      },
      [this](std::shared_ptr<const MeshLayer> layer) {
        if (mesh_annotation_ || scene_edit_) return;  // 3D labelling or editing began meanwhile
        mesh_ = std::move(layer);
        if (mesh_->unavailable) {
          Report(std::string("this mesh has no ") + MeshColoringName(*mesh_->unavailable) +
                 " colours; coloured by " + MeshColoringName(mesh_->coloring));
        }
        emit MeshChanged();
      });
}

void Workspace::LoadOctree() {
  if (!model_ || !view_.visible(SceneLayer::kOctree) || !model_->octree_file()) {
    if (model_ && !model_->octree_file()) {
      octree_.reset();
      UpdateVoxels();
    }
    return;
  }
  const std::filesystem::path file = *model_->octree_file();
  if (octree_ && octree_path_ == file) return;
  octree_path_ = file;
  // Reading a large tree takes seconds (2.3 s for the demo's 4.9 M leaves): in the background,
  // so that the mesh and the map show at once and the window stays responsive.
  RunJob<std::shared_ptr<const SemanticOctree>>(
      "octree",
      [file](Progress& progress) {
        return std::make_shared<const SemanticOctree>(SemanticOctree::Read(file, progress));
      },
      [this](std::shared_ptr<const SemanticOctree> octree) {
        octree_ = std::move(octree);
        UpdateVoxels();
        UpdateScan();  // its points take the octree's classes
      });
}

void Workspace::UpdateVoxels() {
  voxels_ = octree_ ? CollectVoxels(*octree_, view_.octree) : VoxelSet();
  if (octree_ && voxels_.level != view_.octree.max_level) {
    Report("octree: " + std::to_string(voxels_.centres.size()) + " cells at level " +
           std::to_string(voxels_.level) + " (coarsened to stay fluid)");
  }
  emit VoxelsChanged();
}

void Workspace::LoadGroundMap() {
  ground_map_.reset();
  if (model_ && model_->map_file()) {
    try {
      const auto start = std::chrono::steady_clock::now();
      ground_map_ = GroundMapLayer::Load(model_->map_file()->parent_path(), model_->trajectory());
      load_seconds_["ground map"] =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    } catch (const Error& e) {
      if (synchronous_) throw;
      emit LoadFinished("ground map", QString::fromStdString(e.what()));
    }
  }
  emit GroundMapChanged();
}

std::optional<ViewCamera> Workspace::FollowCamera() const {
  if (!model_ || view_.follow == CameraFollow::kFree) return std::nullopt;
  const std::vector<Pose>& poses = model_->trajectory();
  if (frame_index_ < 0 || frame_index_ >= static_cast<int>(poses.size())) return std::nullopt;
  const Pose& pose = poses[frame_index_];
  if (view_.follow == CameraFollow::kChase) return ChaseCamera(pose);
  if (!model_->dataset() || model_->dataset()->rig().left.fy <= 0) return std::nullopt;
  return FirstPersonCamera(pose, model_->dataset()->rig().left);
}

void Workspace::SetMarkers(std::vector<Vec3> markers) {
  SEMAP_CHECK(markers.size() <= 2) << markers.size();
  markers_ = std::move(markers);
  emit MarkersChanged();
}

void Workspace::SetFrame(int frame) {
  if (!model_) return;
  const int frames = model_->num_frames();
  frame = frames > 0 ? std::clamp(frame, 0, frames - 1) : 0;
  if (annotation_) {
    try {
      if (!annotation_->Open(frame)) return;  // the open frame could not be saved: stay
    } catch (const Error& e) {
      if (synchronous_) throw;
      Report(e.what());
      return;
    }
  }
  if (frame != frame_index_) step_ = frame > frame_index_ ? 1 : -1;
  frame_index_ = frame;
  ReadFrame();
  emit FrameChanged(frame_index_);
}

void Workspace::ReadFrame() {
  frame_.reset();
  frame_error_.clear();
  if (!model_ || model_->num_frames() == 0) {
    frame_error_ = "no frames";
    return;
  }
  try {
    if (prefetch_ && prefetch_->index == frame_index_) {
      frame_ = prefetch_->images.get();  // read while the last frame was drawn
    } else {
      frame_ = model_->LoadFrame(frame_index_);
    }
  } catch (const Error& e) {
    frame_error_ = e.what();
  }
  // Read the frame the user is likely to step to next, on another core, while this one is drawn:
  // playing needs a frame every 100 ms and reading one takes about 30 (docs/viewer.md).
  prefetch_.reset();
  const int next = frame_index_ + step_;
  if (next >= 0 && next < model_->num_frames()) {
    const SceneModel* model = &*model_;
    prefetch_ = Prefetch{
        next, std::async(std::launch::async, [model, next] { return model->LoadFrame(next); })};
  }
  UpdateScan();
}

void Workspace::UpdateScan() {
  scan_ = ScanPoints();
  if (model_ && view_.visible(SceneLayer::kPoints)) {
    try {
      if (auto scan = FrameScan(*model_, frame_index_, octree_.get())) scan_ = std::move(*scan);
    } catch (const Error& e) {
      if (synchronous_) throw;
      Report(e.what());
    }
  }
  emit ScanChanged();
}

cv::Mat Workspace::ComposedFrame() const {
  if (!model_ || !frame_) return {};
  return ComposeImage(*frame_, model_->labels(), view_.image);
}

std::optional<cv::Point> Workspace::FramePixelAt(const cv::Point& composite) const {
  if (!frame_ || frame_->left.empty()) return std::nullopt;
  return FramePixel(composite, frame_->left.size(), view_.image);
}

void Workspace::StartAnnotation(AnnotationSetup setup) {
  SEMAP_CHECK(model_.has_value()) << "open a project before labelling it";
  if (static_cast<int>(setup.frames.size()) != model_->num_frames()) {
    throw Error(setup.project, "labels " + std::to_string(setup.frames.size()) + " frames, but " +
                                   model_->source().string() + " has " +
                                   std::to_string(model_->num_frames()));
  }
  StopAnnotation();
  StopMeshAnnotation();
  StopSceneEdit();
  annotation_ = std::make_unique<AnnotationSession>(std::move(setup));
  connect(annotation_.get(), &AnnotationSession::Message, this, &Workspace::Message);
  const int start = annotation_->status(frame_index_) == FrameStatus::kDone
                        ? std::max(0, annotation_->NextUnfinished(frame_index_))
                        : frame_index_;
  annotation_->Open(start);
  frame_index_ = start;
  ReadFrame();
  emit AnnotationChanged();
  emit FrameChanged(frame_index_);
}

void Workspace::StopAnnotation() {
  if (!annotation_) return;
  std::string error;
  if (annotation_->dirty() && !annotation_->Save(&error)) Report(error);
  annotation_.reset();
  SetTool(std::make_unique<InspectTool>(*this));
  emit AnnotationChanged();
}

int Workspace::PrelabelNeighbours(int radius) {
  if (!annotation_ || !model_ || !model_->project_dir() || !model_->dataset() ||
      model_->trajectory().size() != static_cast<size_t>(model_->num_frames())) {
    throw Error("pre-labelling needs a project's frames being labelled, with their poses");
  }
  const ProjectLayout layout(*model_->project_dir());
  if (!std::filesystem::exists(layout.FusionMesh())) {
    throw Error(layout.FusionMesh(), "does not exist: the labels are lifted onto the fused mesh");
  }
  std::string error;
  if (annotation_->dirty() && !annotation_->Save(&error)) throw Error(error);
  const int frame = annotation_->index();
  std::vector<int> targets;
  for (int f = std::max(0, frame - radius); f <= std::min(model_->num_frames() - 1, frame + radius);
       ++f) {
    if (f != frame && annotation_->status(f) == FrameStatus::kEmpty) targets.push_back(f);
  }
  if (targets.empty()) return 0;
  const Dataset& dataset = *model_->dataset();
  const std::filesystem::path scratch =
      std::filesystem::temp_directory_path() /
      ("semap-prelabel-" + std::to_string(QCoreApplication::applicationPid()));
  struct Cleanup {
    std::filesystem::path dir;
    ~Cleanup() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  } cleanup{scratch};
  const FrameLabelSource source = ResolveLabelSource("annotations", layout.dir(), dataset);
  PropagateFrameLabels(dataset, model_->trajectory(), ReadPlyMesh(layout.FusionMesh()), frame,
                       source, targets, GtExportOptions{}, annotation_->labels(), scratch,
                       NullProgress());
  const GtExportLayout exported(scratch);
  int done = 0;
  for (const int f : targets) {
    FrameAnnotation labels;
    labels.labels = ReadImage(exported.Labels(f));
    labels.instances = cv::Mat(labels.labels.size(), CV_16UC1, cv::Scalar(0));
    done += annotation_->Prelabel(f, labels);
  }
  return done;
}

void Workspace::StartMeshAnnotation(MeshAnnotationSetup setup) {
  SEMAP_CHECK(model_.has_value()) << "open a project before labelling its mesh";
  auto session = std::make_unique<MeshAnnotationSession>(std::move(setup));
  StopAnnotation();
  StopMeshAnnotation();
  StopSceneEdit();
  mesh_annotation_ = std::move(session);
  MeshAnnotationSession* s = mesh_annotation_.get();
  connect(s, &MeshAnnotationSession::Message, this, &Workspace::Message);
  ShowMeshAnnotation();
  // Edits recolour their faces; one that shows or hides a face redraws the layer.
  connect(s, &MeshAnnotationSession::Changed, this, [this](const std::vector<int>& faces) {
    const std::vector<uint8_t>& labels = mesh_annotation_->annotation().labels;
    const std::set<int>& hidden = mesh_tools_.hidden_classes;
    for (const int f : faces) {
      const bool drawn = !mesh_->face_map || mesh_->face_map->drawn_face[f] >= 0;
      if (drawn == !hidden.contains(labels[f])) continue;
      ShowMeshAnnotation();
      emit MeshChanged();
      return;
    }
    auto recoloured = std::make_shared<MeshLayer>(*mesh_);
    const std::vector<Rgb> palette = LabelPalette(mesh_annotation_->labels());
    for (const int f : faces) {
      const int drawn = mesh_->face_map ? mesh_->face_map->drawn_face[f] : f;
      recoloured->colors.colors[drawn] = palette[labels[f]];
    }
    mesh_ = std::move(recoloured);
    emit MeshColorsChanged();
  });
  SetTool(std::make_unique<MeshLabelTool>(*this));
  if (s->recovered() > 0) {
    Report("recovered " + std::to_string(s->recovered()) + " unsaved mesh edits from the journal");
  }
  emit MeshChanged();
  emit MeshAnnotationChanged();
}

void Workspace::ShowMeshAnnotation() {
  const MeshAnnotationSession& s = *mesh_annotation_;
  const std::vector<uint8_t>& labels = s.annotation().labels;
  const std::set<int>& hidden = mesh_tools_.hidden_classes;
  const std::vector<Rgb> palette = LabelPalette(s.labels());
  auto layer = std::make_shared<MeshLayer>();
  layer->name = "hand-labelled";
  layer->coloring = MeshColoring::kLabel;
  layer->colors.per_face = true;
  if (hidden.empty()) {
    layer->mesh = std::make_shared<TriangleMesh>(s.mesh());
    for (const uint8_t l : labels) layer->colors.colors.push_back(palette[l]);
  } else {
    auto drawn = std::make_shared<TriangleMesh>();
    drawn->vertices = s.mesh().vertices;
    auto map = std::make_shared<MeshLayer::FaceMap>();
    map->drawn_face.assign(labels.size(), -1);
    for (size_t f = 0; f < labels.size(); ++f) {
      if (hidden.contains(labels[f])) continue;
      map->drawn_face[f] = static_cast<int>(drawn->faces.size());
      map->source_faces.push_back(static_cast<int>(f));
      drawn->faces.push_back(s.mesh().faces[f]);
      layer->colors.colors.push_back(palette[labels[f]]);
    }
    layer->mesh = std::move(drawn);
    layer->face_map = std::move(map);
  }
  mesh_ = std::move(layer);
}

void Workspace::SetHiddenClasses(std::set<int> classes) {
  mesh_tools_.hidden_classes = std::move(classes);
  if (!mesh_annotation_) return;
  ShowMeshAnnotation();
  emit MeshChanged();
}

void Workspace::StopMeshAnnotation() {
  if (!mesh_annotation_) return;
  CloseMeshAnnotation();
  mesh_.reset();
  LoadMesh();
}

void Workspace::CloseMeshAnnotation() {
  if (!mesh_annotation_) return;
  std::string error;
  if (mesh_annotation_->dirty() && !mesh_annotation_->Save(&error)) Report(error);
  mesh_annotation_.reset();
  SetTool(std::make_unique<InspectTool>(*this));
  emit MeshAnnotationChanged();
}

void Workspace::SetTool(std::unique_ptr<Tool> tool) {
  SEMAP_CHECK(tool != nullptr);
  tool_ = std::move(tool);
}

void Workspace::Report(const std::string& text) { emit Message(QString::fromStdString(text)); }

// Here, not in workspace_scene_edit.cc: RunJob is defined in this file.
void Workspace::ReRenderGroundTruth() {
  if (!scene_edit_) throw Error("edit a scene first");
  RunJob<SceneEditSession::ReRendered>(
      "ground truth", scene_edit_->ReRenderJob(), [this](SceneEditSession::ReRendered done) {
        emit SceneReRendered(QString::fromStdString(done.labels.string()),
                             QString::fromStdString(done.dataset.string()),
                             QString::fromStdString(done.summary));
      });
}

}  // namespace semap::ui
