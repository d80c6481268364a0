#include "ui/workspace/annotation_session.h"

#include <algorithm>
#include <condition_variable>
#include <mutex>
#include <opencv2/core.hpp>
#include <thread>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/dataset.h"
#include "io/frame_labels.h"
#include "io/image_io.h"
#include "io/label_image.h"
#include "ui/workspace/patch_command.h"

namespace semap::ui {
namespace fs = std::filesystem;

namespace {

// Each frame keeps its own history; 64 MB holds thousands of brush strokes (a 20-pixel dab
// changes ~300 pixels, ~2 KB).
constexpr std::size_t kHistoryBytesPerFrame = std::size_t{64} << 20;

cv::Mat ReadSource(const fs::path& path, const LabelSet& labels, cv::Size size) {
  cv::Mat ids = ReadLabelImage(path, labels);
  if (ids.size() != size) {
    throw Error(path, "is " + std::to_string(ids.cols) + "x" + std::to_string(ids.rows) +
                          "; its image is " + std::to_string(size.width) + "x" +
                          std::to_string(size.height));
  }
  return ids;
}

QRect ToQRect(const cv::Rect& r) { return {r.x, r.y, r.width, r.height}; }

}  // namespace

std::vector<AnnotatedFrame> FramesOfDataset(const fs::path& dataset_path, const fs::path& project) {
  const Dataset dataset = Dataset::Open(dataset_path);
  const ProjectLayout layout(project);
  std::vector<AnnotatedFrame> frames;
  for (int i = 0; i < dataset.size(); ++i) {
    AnnotatedFrame f;
    f.stem = FrameStem(i);
    f.image = dataset.frames()[i].left;
    f.ground_truth = dataset.frames()[i].gt_labels;
    const fs::path predicted = LabelIndexPath(layout.LabelsDir(), f.stem);
    if (fs::exists(predicted)) f.prediction = predicted;
    frames.push_back(std::move(f));
  }
  return frames;
}

std::vector<AnnotatedFrame> FramesOfProject(const fs::path& project) {
  const Project opened = Project::Open(project);
  const nlohmann::json& source = opened.dataset();
  const auto path = source.find("path");
  if (path == source.end() || !path->is_string()) {
    throw Error(opened.manifest_path(), "names no dataset to label");
  }
  if (IsPlainImageFolder(path->get<std::string>())) {
    const auto folder = [&](const char* key) {
      const auto it = source.find(key);
      return it != source.end() && it->is_string() ? fs::path(it->get<std::string>()) : fs::path();
    };
    return FramesOfImageFolder(path->get<std::string>(), folder("ground_truth"),
                               folder("prediction"));
  }
  return FramesOfDataset(path->get<std::string>(), project);
}

std::vector<AnnotatedFrame> FramesOfImageFolder(const fs::path& images,
                                                const fs::path& ground_truth,
                                                const fs::path& prediction) {
  const std::vector<std::string> label_images = {".png", ".pgm", ".ppm"};
  std::map<std::string, fs::path> truth, predicted;
  if (!ground_truth.empty()) truth = FilesByStem(ground_truth, label_images);
  if (!prediction.empty()) {
    // A labels folder (index/, as `semap label` writes) or label images directly.
    predicted = FilesByStem(HasFrameLabels(prediction) ? LabelIndexDir(prediction) : prediction,
                            label_images);
  }
  std::vector<AnnotatedFrame> frames;
  for (const fs::path& image : ListImageFiles(images)) {
    AnnotatedFrame f;
    f.stem = image.stem().string();
    f.image = image;
    if (const auto it = truth.find(f.stem); it != truth.end()) f.ground_truth = it->second;
    if (const auto it = predicted.find(f.stem); it != predicted.end()) f.prediction = it->second;
    frames.push_back(std::move(f));
  }
  return frames;
}

AnnotationSetup MakeAnnotationSetup(const fs::path& source, const std::string& labelset,
                                    const std::string& from, fs::path project,
                                    const fs::path& ground_truth, const fs::path& prediction) {
  AnnotationSetup setup;
  setup.from = from;
  std::optional<std::string> dataset_labels;
  const bool folder = IsPlainImageFolder(source);
  if (Project::Exists(source)) {
    if (project.empty()) project = source;
    setup.frames = FramesOfProject(source);
    const std::string path = Project::Open(source).dataset()["path"].get<std::string>();
    if (!IsPlainImageFolder(path)) dataset_labels = Dataset::Open(path).gt_label_set();
  } else if (folder) {
    setup.frames = FramesOfImageFolder(source, ground_truth, prediction);
  } else {
    const Dataset dataset = Dataset::Open(source);
    dataset_labels = dataset.gt_label_set();
    if (project.empty()) project = fs::path(fs::absolute(source).filename().string() + "-labels");
    setup.frames = FramesOfDataset(source, project);
  }
  if (project.empty()) {
    project = fs::path(fs::absolute(source).lexically_normal().filename().string() + "-labels");
  }
  // Labels already kept there say their set.
  if (labelset.empty()) {
    if (auto kept = AnnotationLabelSet(ProjectLayout(project))) dataset_labels = kept;
  }
  if (labelset.empty() && !dataset_labels) {
    throw Error(source, folder ? "is a plain image folder: give its label set (--labelset NAME)"
                               : "has no ground-truth label set: give --labelset NAME");
  }
  setup.labels = LabelSet::Load(labelset.empty() ? *dataset_labels : labelset);
  if (dataset_labels && *dataset_labels != setup.labels.name()) {
    // The dataset's ground truth is of another set: it cannot be a source of these labels.
    for (AnnotatedFrame& f : setup.frames) f.ground_truth.reset();
  }
  setup.project = project;
  if (!Project::Exists(project)) {
    Project created = Project::OpenOrCreate(project);
    nlohmann::json described = {{"path", fs::absolute(source).lexically_normal().string()},
                                {"kind", folder ? "images" : "dataset"}};
    if (!ground_truth.empty()) described["ground_truth"] = fs::absolute(ground_truth).string();
    if (!prediction.empty()) described["prediction"] = fs::absolute(prediction).string();
    created.SetDataset(described);
    created.Save();
  }
  return setup;
}

// The superpixels of one frame, computed in a background thread, finest last.
struct AnnotationSession::SuperpixelJob {
  std::mutex mutex;
  std::condition_variable ready_cv;
  std::array<cv::Mat, kNumSuperpixelScales> ids;
  std::array<bool, kNumSuperpixelScales> ready{};
  std::atomic<bool> cancelled{false};
  std::thread thread;
};

class AnnotationSession::Inputs : public LabelOpInputs {
 public:
  explicit Inputs(AnnotationSession& session) : session_(session) {}
  const cv::Mat& Superpixels(SuperpixelScale scale) override { return session_.Superpixels(scale); }
  const cv::Mat* Source(const std::string& name) override { return session_.Source(name); }

 private:
  AnnotationSession& session_;
};

AnnotationSession::AnnotationSession(AnnotationSetup setup, QObject* parent)
    : QObject(parent),
      setup_(std::move(setup)),
      store_(ProjectLayout(setup_.project), setup_.labels) {
  if (setup_.frames.empty()) throw Error(setup_.project, "has no frames to label");
  SetStart(setup_.from);
  EnsureWritableDir(store_.layout().AnnotationsDir());
  status_ = store_.ReadStatus();
  store_.WriteStatus(status_);  // records the label set from the start
  autosave_.setSingleShot(true);
  if (setup_.autosave_ms > 0) autosave_.setInterval(setup_.autosave_ms);
  connect(&autosave_, &QTimer::timeout, this, [this] { Save(); });
}

AnnotationSession::~AnnotationSession() {
  if (dirty()) Save();
  if (superpixels_) {
    superpixels_->cancelled = true;
    if (superpixels_->thread.joinable()) superpixels_->thread.join();
  }
}

void AnnotationSession::SetStart(const std::string& from) {
  if (from != "empty" && from != "prediction" && from != "gt") {
    throw Error("--from must be prediction, gt or empty, got \"" + from + "\"");
  }
  setup_.from = from;
}

int AnnotationSession::IndexOf(const std::string& stem) const {
  for (int i = 0; i < num_frames(); ++i) {
    if (setup_.frames[i].stem == stem) return i;
  }
  return -1;
}

bool AnnotationSession::Open(int index) {
  SEMAP_CHECK(index >= 0 && index < num_frames()) << index;
  if (index == index_) return true;
  if (dirty() && !Save()) return false;
  const AnnotatedFrame& info = setup_.frames[index];
  cv::Mat image = ReadImage(info.image, ImageMode::kColor);
  std::map<std::string, cv::Mat> sources;
  if (info.prediction) sources["prediction"] = ReadSource(*info.prediction, labels(), image.size());
  if (info.ground_truth) sources["gt"] = ReadSource(*info.ground_truth, labels(), image.size());

  // The superpixels of the new frame start at once, in the background.
  if (superpixels_) {
    superpixels_->cancelled = true;
    if (superpixels_->thread.joinable()) superpixels_->thread.join();
  }
  auto job = std::make_shared<SuperpixelJob>();
  job->thread = std::thread([job, image] {
    for (const SuperpixelScale scale :
         {SuperpixelScale::kMedium, SuperpixelScale::kCoarse, SuperpixelScale::kFine}) {
      if (job->cancelled) return;
      cv::Mat ids = ComputeSuperpixels(image, AnnotationSuperpixelOptions(scale)).labels;
      const std::lock_guard<std::mutex> lock(job->mutex);
      job->ids[static_cast<int>(scale)] = std::move(ids);
      job->ready[static_cast<int>(scale)] = true;
      job->ready_cv.notify_all();
    }
  });
  superpixels_ = std::move(job);
  image_ = std::move(image);
  sources_ = std::move(sources);
  index_ = index;

  int recovered = 0;
  if (!frames_.contains(index)) {
    FrameState state;
    state.history = std::make_unique<CommandStack>(kHistoryBytesPerFrame);
    if (auto saved = store_.Read(info.stem, image_.size())) {
      state.annotation = std::move(*saved);
    } else {
      const cv::Mat* from = Source(setup_.from);
      state.annotation.labels =
          from != nullptr ? from->clone()
                          : cv::Mat(image_.size(), CV_8UC1,
                                    cv::Scalar(labels().has_void() ? labels().void_id() : 255));
      state.annotation.instances = cv::Mat(image_.size(), CV_16UC1, cv::Scalar(0));
    }
    frames_[index] = std::move(state);
    // A crash left these operations journalled but not saved: do them again.
    const std::vector<LabelOp> journal = store_.ReadJournal(info.stem);
    for (const LabelOp& op : journal) {
      if (op.kind == LabelOp::Kind::kUndo) {
        frames_[index].history->Undo();
      } else if (op.kind == LabelOp::Kind::kRedo) {
        frames_[index].history->Redo();
      } else {
        Push(op, 0);
      }
    }
    recovered = static_cast<int>(journal.size());
  }
  double max_instance = 0;
  cv::minMaxLoc(state().annotation.instances, nullptr, &max_instance);
  instance_ = static_cast<int>(max_instance) + 1;
  if (recovered > 0) {
    emit Recovered(index, recovered);
    ScheduleAutosave();
  }
  emit FrameOpened(index);
  return true;
}

const cv::Mat* AnnotationSession::Source(const std::string& name) const {
  const auto it = sources_.find(name);
  return it == sources_.end() ? nullptr : &it->second;
}

const cv::Mat& AnnotationSession::Superpixels(SuperpixelScale scale) {
  SEMAP_CHECK(superpixels_ != nullptr) << "no frame is open";
  std::unique_lock<std::mutex> lock(superpixels_->mutex);
  const int i = static_cast<int>(scale);
  superpixels_->ready_cv.wait(lock, [&] { return superpixels_->ready[i]; });
  return superpixels_->ids[i];
}

void AnnotationSession::Push(const LabelOp& op, std::uint64_t merge_key) {
  Inputs inputs(*this);
  LabelEdit edit = ComputeEdit(state().annotation, op, labels(), inputs);
  if (edit.empty()) return;
  FrameAnnotation& a = state().annotation;
  state().history->Push(std::make_unique<PatchCommand>(
      LabelOpName(op.kind),
      std::vector<PatchCommand::Part>{{&a.labels, std::move(edit.labels)},
                                      {&a.instances, std::move(edit.instances)}},
      merge_key, [this](const std::vector<PatchCommand::Part>& parts) {
        cv::Rect box;
        for (const auto& part : parts) box |= part.second.Bounds();
        emit Changed(ToQRect(box));
      }));
}

void AnnotationSession::Journal(const LabelOp& op) {
  try {
    store_.AppendJournal(frame_info(index_).stem, op);
  } catch (const Error& e) {
    emit Message(QString("the edit is not journalled (it is lost if Semap is killed before "
                         "the next save): %1")
                     .arg(e.what()));
  }
}

void AnnotationSession::Apply(const LabelOp& op) {
  if (index_ < 0) return;
  if (op.kind == LabelOp::Kind::kUndo) return Undo();
  if (op.kind == LabelOp::Kind::kRedo) return Redo();
  try {
    Push(op, 0);
  } catch (const Error& e) {
    emit Message(QString::fromStdString(e.what()));
    return;
  }
  Journal(op);
  MarkInProgress();
  ScheduleAutosave();
}

void AnnotationSession::ApplyPart(const LabelOp& part, std::uint64_t stroke) {
  if (index_ < 0) return;
  try {
    Push(part, stroke);
  } catch (const Error& e) {
    emit Message(QString::fromStdString(e.what()));
  }
}

void AnnotationSession::FinishStroke(const LabelOp& whole) {
  if (index_ < 0) return;
  Journal(whole);
  MarkInProgress();
  ScheduleAutosave();
}

void AnnotationSession::Undo() {
  if (index_ < 0 || !state().history->CanUndo()) return;
  state().history->Undo();
  Journal(LabelOp{.kind = LabelOp::Kind::kUndo});
  ScheduleAutosave();
}

void AnnotationSession::Redo() {
  if (index_ < 0 || !state().history->CanRedo()) return;
  state().history->Redo();
  Journal(LabelOp{.kind = LabelOp::Kind::kRedo});
  ScheduleAutosave();
}

bool AnnotationSession::Save(std::string* error) {
  if (index_ < 0) return true;
  try {
    store_.Write(frame_info(index_).stem, state().annotation);
    store_.WriteStatus(status_);
  } catch (const Error& e) {
    if (error != nullptr) *error = e.what();
    emit SaveFailed(QString::fromStdString(e.what()));
    return false;
  }
  state().history->SetClean();
  autosave_.stop();
  emit Saved(index_);
  return true;
}

void AnnotationSession::DiscardChanges() {
  if (index_ < 0) return;
  store_.ClearJournal(frame_info(index_).stem);
  frames_.erase(index_);
  index_ = -1;
  autosave_.stop();
}

void AnnotationSession::ScheduleAutosave() {
  if (setup_.autosave_ms > 0 && !autosave_.isActive()) autosave_.start();
}

FrameStatus AnnotationSession::status(int index) const {
  const auto it = status_.find(frame_info(index).stem);
  if (it != status_.end()) return it->second;
  return fs::exists(store_.layout().AnnotationLabels(frame_info(index).stem))
             ? FrameStatus::kInProgress
             : FrameStatus::kEmpty;
}

bool AnnotationSession::Prelabel(int index, const FrameAnnotation& annotation) {
  SEMAP_CHECK(index >= 0 && index < num_frames()) << index;
  if (index == index_) return false;
  const std::string& stem = setup_.frames[index].stem;
  if (std::filesystem::exists(store_.layout().AnnotationLabels(stem))) return false;
  const auto cached = frames_.find(index);
  if (cached != frames_.end()) {
    if (!cached->second.history->IsClean()) return false;
    frames_.erase(cached);  // opened before, untouched: it opens from the new file
  }
  store_.Write(stem, annotation);
  SetStatus(index, FrameStatus::kInProgress);
  return true;
}

void AnnotationSession::SetStatus(int index, FrameStatus status) {
  status_[frame_info(index).stem] = status;
  try {
    store_.WriteStatus(status_);
  } catch (const Error& e) {
    emit Message(QString::fromStdString(e.what()));
  }
  emit StatusChanged();
}

void AnnotationSession::MarkInProgress() {
  if (status(index_) == FrameStatus::kEmpty) {
    status_[frame_info(index_).stem] = FrameStatus::kInProgress;
    emit StatusChanged();
  }
}

int AnnotationSession::NextUnfinished(int from) const {
  for (int k = 1; k <= num_frames(); ++k) {
    const int i = ((from + k) % num_frames() + num_frames()) % num_frames();
    if (status(i) != FrameStatus::kDone) return i;
  }
  return -1;
}

std::array<int, 3> AnnotationSession::StatusCounts() const {
  std::array<int, 3> counts{};
  for (int i = 0; i < num_frames(); ++i) ++counts[static_cast<int>(status(i))];
  return counts;
}

int AnnotationSession::NewInstance() { return ++instance_; }

void AnnotationSession::SetLabel(int label) {
  if (!labels().IsClass(label) && !(labels().has_void() && label == labels().void_id())) return;
  label_ = label;
  emit LabelChanged(label);
}

}  // namespace semap::ui
