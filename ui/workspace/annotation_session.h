#pragma once
// Hand-labelling ground truth, without a display: the frames to label, each frame's labels and
// instances with its own undo history, the sources to start from or take from (the labels
// stage's prediction, the dataset's ground truth), the superpixels of the frame at three
// scales (computed in the background), frame status, and never losing work: every operation
// is journalled (durably) before it counts, frames are saved atomically on frame change, on
// request and 30 s after the first unsaved change, and a journal left by a killed process is
// replayed when its frame opens again. The GUI's tools and `semap annotate --script` both drive
// it through LabelOps, so a script does exactly what the same clicks do.

#include <QObject>
#include <QRect>
#include <QString>
#include <QTimer>
#include <array>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/label_set.h"
#include "edit/annotation_store.h"
#include "edit/label_ops.h"
#include "ui/workspace/command_stack.h"

namespace semap::ui {

/// One frame to label: its image and the labellings beside it.
struct AnnotatedFrame {
  std::string stem;  ///< file stem of its annotation: "%06d" for datasets, the image's own
  std::filesystem::path image;
  std::optional<std::filesystem::path> ground_truth;  ///< index or palette label image
  std::optional<std::filesystem::path> prediction;    ///< index or palette label image
};

/// How a labelling session starts.
struct AnnotationSetup {
  /// The project whose annotations/ folder holds the work (created when missing).
  std::filesystem::path project;
  LabelSet labels;
  std::vector<AnnotatedFrame> frames;
  /// A frame with no saved annotation starts from "empty" (void), "prediction" or "gt".
  std::string from = "empty";
  /// Unsaved changes are saved after this long; <= 0 disables the timer (scripts).
  int autosave_ms = 30000;
};

/// The frames of a project (its dataset's, with the labels stage's prediction) or of a plain
/// image folder (with `ground_truth` and `prediction` folders of label images by stem, when
/// given). Throws semap::Error naming the folder when it has no images.
std::vector<AnnotatedFrame> FramesOfProject(const std::filesystem::path& project);
std::vector<AnnotatedFrame> FramesOfDataset(const std::filesystem::path& dataset,
                                            const std::filesystem::path& project);
std::vector<AnnotatedFrame> FramesOfImageFolder(const std::filesystem::path& images,
                                                const std::filesystem::path& ground_truth,
                                                const std::filesystem::path& prediction);

/// The session for `source`, a project, a dataset or a plain image folder (`semap annotate`):
///  - `labelset` "" = the dataset's ground-truth label set (an image folder needs one);
///  - `project` "" = the project itself, else `<name>-labels` in the current folder for a
///    dataset or an image folder (its manifest names the source);
///  - `ground_truth` and `prediction`: folders of label images by stem, for image folders.
/// Throws semap::Error naming what is missing or malformed.
AnnotationSetup MakeAnnotationSetup(const std::filesystem::path& source,
                                    const std::string& labelset, const std::string& from,
                                    std::filesystem::path project,
                                    const std::filesystem::path& ground_truth = {},
                                    const std::filesystem::path& prediction = {});

class AnnotationSession : public QObject {
  Q_OBJECT

 public:
  /// Throws semap::Error for a setup without frames, an unknown `from`, an unreadable status
  /// file or project folder.
  explicit AnnotationSession(AnnotationSetup setup, QObject* parent = nullptr);
  /// Saves the open frame when it is dirty (errors are reported, not thrown).
  ~AnnotationSession() override;

  const LabelSet& labels() const { return setup_.labels; }
  const AnnotationStore& store() const { return store_; }
  int num_frames() const { return static_cast<int>(setup_.frames.size()); }
  const AnnotatedFrame& frame_info(int index) const { return setup_.frames.at(index); }
  /// The frame open now (-1 before the first Open).
  int index() const { return index_; }
  /// Index of the frame with this stem, -1 when none.
  int IndexOf(const std::string& stem) const;
  /// What frames opened from now on start from when they have no saved annotation
  /// ("empty", "prediction" or "gt"); throws semap::Error for another word.
  void SetStart(const std::string& from);

  /// Opens frame `index`, first saving the open one when it is dirty; false (the open frame
  /// stays, SaveFailed says why) when that save fails. Its labels are the saved annotation,
  /// with a journal left by a crash replayed onto it (Recovered), else the setup's `from`.
  /// Throws semap::Error when the frame's image or an annotation file cannot be read.
  bool Open(int index);
  const FrameAnnotation& annotation() const { return state().annotation; }
  /// The frame's image, BGR.
  const cv::Mat& image() const { return image_; }
  /// The frame's other labellings ("prediction", "gt"): null when it has none.
  const cv::Mat* Source(const std::string& name) const;
  /// Superpixel ids of the open frame at `scale`, waiting for the background computation.
  const cv::Mat& Superpixels(SuperpixelScale scale);

  /// Applies a whole action (a polygon, a click, a finished stroke): one undo step, journalled.
  /// Ops that fail (a take from a missing source) are reported by Message and change nothing.
  void Apply(const LabelOp& op);
  /// Applies one part of an action still in progress (a stroke's segment), merged with the
  /// other parts of `stroke` into one undo step; FinishStroke journals the whole action.
  void ApplyPart(const LabelOp& part, std::uint64_t stroke);
  void FinishStroke(const LabelOp& whole);
  void Undo();
  void Redo();
  /// The open frame's undo history.
  const CommandStack& history() const { return *state().history; }

  /// Unsaved changes on the open frame.
  bool dirty() const { return index_ >= 0 && !state().history->IsClean(); }
  /// Saves the open frame and the status file atomically; on failure the frame stays dirty,
  /// `error` (when given) and SaveFailed say why.
  bool Save(std::string* error = nullptr);
  /// Drops the open frame's unsaved changes and its journal (the user said so); no frame is
  /// open afterwards.
  void DiscardChanges();

  /// Gives frame `index` these labels as its saved labels (status "in progress") when it has
  /// none yet: no saved file, not the open frame, no unsaved changes. Returns whether it did.
  bool Prelabel(int index, const FrameAnnotation& annotation);
  FrameStatus status(int index) const;
  void SetStatus(int index, FrameStatus status);
  /// The next frame after `from` (wrapping) that is not done; -1 when all are.
  int NextUnfinished(int from) const;
  /// Frames per status.
  std::array<int, 3> StatusCounts() const;

  /// The instance id the next countable-class edit gets; NewInstance() starts another.
  int instance() const { return instance_; }
  int NewInstance();
  /// The class the tools paint with.
  int label() const { return label_; }
  void SetLabel(int label);

 signals:
  void FrameOpened(int index);
  /// Pixels changed inside `rect` (frame pixels) by an edit, undo or redo.
  void Changed(const QRect& rect);
  void StatusChanged();
  void Saved(int index);
  void SaveFailed(const QString& message);
  /// `operations` journalled operations of frame `index` were replayed after a crash.
  void Recovered(int index, int operations);
  void LabelChanged(int label);
  void Message(const QString& text);

 private:
  struct FrameState {
    FrameAnnotation annotation;
    std::unique_ptr<CommandStack> history;
  };
  struct SuperpixelJob;
  class Inputs;

  FrameState& state() { return frames_.at(index_); }
  const FrameState& state() const { return frames_.at(index_); }
  void Push(const LabelOp& op, std::uint64_t merge_key);
  void Journal(const LabelOp& op);
  void ScheduleAutosave();
  void MarkInProgress();

  AnnotationSetup setup_;
  AnnotationStore store_;
  std::map<int, FrameState> frames_;  ///< the frames opened in this session
  std::map<std::string, FrameStatus> status_;
  int index_ = -1;
  cv::Mat image_;
  std::map<std::string, cv::Mat> sources_;
  std::shared_ptr<SuperpixelJob> superpixels_;
  int instance_ = 1;
  int label_ = 0;
  QTimer autosave_;
};

}  // namespace semap::ui
