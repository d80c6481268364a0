#pragma once
// Hand-labelling as operations: one LabelOp is one user action (a brush stroke, a polygon, a
// superpixel click or drag, a flood fill, "take from another labelling", undo, redo). The
// viewer's tools, annotation scripts and the recovery journal all speak it, and ComputeEdit
// turns it into patches of a frame's label and instance images (edit/image_patch.h) without
// changing them, so that the caller applies them as undoable commands.
//
// JSON form (annotation scripts, docs/annotation.md): {"op": "brush" | "erase" | "polygon" |
// "superpixel" | "flood" | "take" | "undo" | "redo", "points": [[x, y], ...] (or "x", "y"),
// "radius", "label", "scale": "fine" | "medium" | "coarse", "source": "prediction" | "gt",
// "shape": "stroke" | "polygon" (take), "protect": "none" | "void" | "class",
// "protect_label", "instance"}.

#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "core/label_set.h"
#include "edit/image_patch.h"
#include "edit/label_tools.h"
#include "segmentation/superpixels.h"

namespace semap {

/// The labels of one frame being annotated.
struct FrameAnnotation {
  cv::Mat labels;     ///< CV_8UC1 class ids; the label set's void where unlabelled
  cv::Mat instances;  ///< CV_16UC1 instance ids of countable classes; 0 = none
};

/// A frame's progress, shown on the timeline.
enum class FrameStatus { kEmpty, kInProgress, kDone };
const char* FrameStatusName(FrameStatus status);
/// "empty" | "in progress" | "done"; throws semap::Error for anything else.
FrameStatus ParseFrameStatus(const std::string& name);

/// The three superpixel scales of the superpixel tool.
enum class SuperpixelScale { kFine, kMedium, kCoarse };
inline constexpr int kNumSuperpixelScales = 3;
const char* SuperpixelScaleName(SuperpixelScale scale);
/// SLIC at that scale: regions of about 8, 16 and 32 pixels. The GUI and scripts both use this,
/// so that the same image gives the same superpixels.
SuperpixelOptions AnnotationSuperpixelOptions(SuperpixelScale scale);

struct LabelOp {
  enum class Kind { kBrush, kErase, kPolygon, kSuperpixel, kFlood, kTake, kUndo, kRedo };
  Kind kind = Kind::kBrush;
  std::vector<cv::Point2d> points;  ///< stroke, polygon vertices, superpixel points, flood seed
  double radius = 6;                ///< brush, erase, take along a stroke: pixels
  int label = 0;                    ///< brush, polygon, superpixel, flood
  SuperpixelScale scale = SuperpixelScale::kMedium;
  std::string source = "prediction";  ///< take: "prediction" or "gt"
  bool polygon = false;               ///< take: inside the polygon `points`, not along a stroke
  Protection protection;              ///< brush, polygon, superpixel, take
  int instance = 0;                   ///< given to pixels of countable classes (0: none)

  bool is_history() const { return kind == Kind::kUndo || kind == Kind::kRedo; }
  /// The JSON form above (every field the kind uses).
  nlohmann::json ToJson() const;
  /// Throws semap::Error naming `where` and the problem for an unknown op or a malformed field.
  static LabelOp FromJson(const nlohmann::json& j, const std::string& where);
  /// Throws semap::Error naming `where` when a label is not a class (or the void for erase),
  /// a point lies outside an image of `size`, or the radius is not positive.
  void Check(cv::Size size, const LabelSet& labels, const std::string& where) const;
};
const char* LabelOpName(LabelOp::Kind kind);

/// What an op reads besides the annotation.
class LabelOpInputs {
 public:
  virtual ~LabelOpInputs() = default;
  /// Superpixel ids (CV_32SC1) of the frame at `scale`.
  virtual const cv::Mat& Superpixels(SuperpixelScale scale) = 0;
  /// Another labelling of the frame ("prediction", "gt"): CV_8UC1, or null when there is none.
  virtual const cv::Mat* Source(const std::string& name) = 0;
};

struct LabelEdit {
  ImagePatch labels, instances;
  bool empty() const { return labels.empty() && instances.empty(); }
};

/// The patches `op` makes on `annotation` (not applied). Undo and redo are not edits (the
/// caller's history does them): they give an empty edit. Throws semap::Error for a take from a
/// source the frame does not have.
LabelEdit ComputeEdit(const FrameAnnotation& annotation, const LabelOp& op, const LabelSet& labels,
                      LabelOpInputs& inputs);

/// The pixels the op would change, before protection (for the tools' previews).
PixelSet OpPixels(const FrameAnnotation& annotation, const LabelOp& op, LabelOpInputs& inputs);

}  // namespace semap
