#include "edit/label_ops.h"

#include <cmath>

#include "core/error.h"
#include "edit/op_json.h"
#include "io/json_fields.h"

namespace semap {

namespace {

using op_json::Fail;
using op_json::Integer;
using op_json::Number;

constexpr json::Names kKindNames{
    std::to_array<json::Named<LabelOp::Kind>>({{LabelOp::Kind::kBrush, "brush"},
                                               {LabelOp::Kind::kErase, "erase"},
                                               {LabelOp::Kind::kPolygon, "polygon"},
                                               {LabelOp::Kind::kSuperpixel, "superpixel"},
                                               {LabelOp::Kind::kFlood, "flood"},
                                               {LabelOp::Kind::kTake, "take"},
                                               {LabelOp::Kind::kUndo, "undo"},
                                               {LabelOp::Kind::kRedo, "redo"}})};
constexpr json::Names kScaleNames{
    std::to_array<json::Named<SuperpixelScale>>({{SuperpixelScale::kFine, "fine"},
                                                 {SuperpixelScale::kMedium, "medium"},
                                                 {SuperpixelScale::kCoarse, "coarse"}})};
constexpr json::Names kStatusNames{
    std::to_array<json::Named<FrameStatus>>({{FrameStatus::kEmpty, "empty"},
                                             {FrameStatus::kInProgress, "in progress"},
                                             {FrameStatus::kDone, "done"}})};
constexpr json::Names kProtectNames{
    std::to_array<json::Named<Protection::Mode>>({{Protection::Mode::kNone, "none"},
                                                  {Protection::Mode::kVoidOnly, "void"},
                                                  {Protection::Mode::kOnlyClass, "class"}})};

bool UsesRadius(LabelOp::Kind k) {
  return k == LabelOp::Kind::kBrush || k == LabelOp::Kind::kErase || k == LabelOp::Kind::kTake;
}
bool UsesLabel(LabelOp::Kind k) {
  return k == LabelOp::Kind::kBrush || k == LabelOp::Kind::kPolygon ||
         k == LabelOp::Kind::kSuperpixel || k == LabelOp::Kind::kFlood;
}

}  // namespace

const char* FrameStatusName(FrameStatus status) { return kStatusNames.Name(status); }

FrameStatus ParseFrameStatus(const std::string& name) {
  return kStatusNames.Parse(name, "unknown frame status");
}

const char* SuperpixelScaleName(SuperpixelScale scale) { return kScaleNames.Name(scale); }

const char* LabelOpName(LabelOp::Kind kind) { return kKindNames.Name(kind); }

SuperpixelOptions AnnotationSuperpixelOptions(SuperpixelScale scale) {
  SuperpixelOptions options;
  switch (scale) {
    case SuperpixelScale::kFine:
      options.region_size_px = 8;
      options.downsample = 1;
      break;
    case SuperpixelScale::kMedium:
      options.region_size_px = 16;
      options.downsample = 2;
      break;
    case SuperpixelScale::kCoarse:
      options.region_size_px = 32;
      options.downsample = 2;
      break;
  }
  return options;
}

nlohmann::json LabelOp::ToJson() const {
  nlohmann::json j = {{"op", kKindNames.Name(kind)}};
  if (is_history()) return j;
  j["points"] = op_json::PointsJson(points);
  if (UsesRadius(kind) && !(kind == Kind::kTake && polygon)) j["radius"] = radius;
  if (UsesLabel(kind)) j["label"] = label;
  if (kind == Kind::kSuperpixel) j["scale"] = kScaleNames.Name(scale);
  if (kind == Kind::kTake) {
    j["source"] = source;
    j["shape"] = polygon ? "polygon" : "stroke";
  }
  if (protection.mode != Protection::Mode::kNone) {
    j["protect"] = kProtectNames.Name(protection.mode);
    if (protection.mode == Protection::Mode::kOnlyClass) j["protect_label"] = protection.label;
  }
  if (instance != 0) j["instance"] = instance;
  return j;
}

LabelOp LabelOp::FromJson(const nlohmann::json& j, const std::string& where) {
  LabelOp op;
  op.kind = kKindNames.Parse(op_json::OpName(j, where), where + ": unknown op");
  for (const auto& [key, value] : j.items()) {
    if (key == "op") continue;
    if (key == "points") {
      op.points = op_json::Points(value, where);
    } else if (key == "x" || key == "y") {
      // A single point: "x" and "y" (superpixel, flood).
    } else if (key == "radius") {
      op.radius = Number(value, where, "radius");
    } else if (key == "label") {
      op.label = Integer(value, where, "label");
    } else if (key == "scale") {
      if (!value.is_string()) Fail(where, "\"scale\" must be fine, medium or coarse");
      op.scale = kScaleNames.Parse(value.get<std::string>(), where + ": unknown scale");
    } else if (key == "source") {
      if (!value.is_string() || (value != "prediction" && value != "gt")) {
        Fail(where, "\"source\" must be prediction or gt");
      }
      op.source = value.get<std::string>();
    } else if (key == "shape") {
      if (!value.is_string() || (value != "stroke" && value != "polygon")) {
        Fail(where, "\"shape\" must be stroke or polygon");
      }
      op.polygon = value == "polygon";
    } else if (key == "protect") {
      if (!value.is_string()) Fail(where, "\"protect\" must be none, void or class");
      op.protection.mode = kProtectNames.Parse(value.get<std::string>(), where + ": protect");
    } else if (key == "protect_label") {
      op.protection.label = Integer(value, where, "protect_label");
    } else if (key == "instance") {
      op.instance = Integer(value, where, "instance");
      if (op.instance < 0 || op.instance > 65535) Fail(where, "\"instance\" must be 0..65535");
    } else {
      Fail(where, "unknown key \"" + key + "\"");
    }
  }
  if (j.contains("x") || j.contains("y")) {
    if (!j.contains("x") || !j.contains("y")) Fail(where, "give both \"x\" and \"y\"");
    op.points.emplace_back(Number(j["x"], where, "x"), Number(j["y"], where, "y"));
  }
  return op;
}

void LabelOp::Check(cv::Size size, const LabelSet& labels, const std::string& where) const {
  if (is_history()) return;
  if (points.empty()) Fail(where, "has no points");
  const bool polygon_shape = kind == Kind::kPolygon || (kind == Kind::kTake && polygon);
  if (polygon_shape && points.size() < 3) Fail(where, "a polygon needs at least 3 points");
  for (const cv::Point2d& p : points) {
    // Points are pixel centres: inside means within the outermost pixels' extent.
    if (!(p.x >= -0.5 && p.y >= -0.5 && p.x <= size.width - 0.5 && p.y <= size.height - 0.5)) {
      Fail(where, "point (" + std::to_string(p.x) + ", " + std::to_string(p.y) +
                      ") is outside the " + std::to_string(size.width) + "x" +
                      std::to_string(size.height) + " image");
    }
  }
  if (UsesRadius(kind) && !polygon_shape && !(radius > 0 && radius <= 1000)) {
    Fail(where, "the radius must be in (0, 1000] pixels");
  }
  if (UsesLabel(kind) && !labels.IsClass(label) &&
      !(labels.has_void() && label == labels.void_id())) {
    Fail(where, "label " + std::to_string(label) + " is not a class of " + labels.name() + " (0.." +
                    std::to_string(labels.num_classes() - 1) + ")");
  }
  if (protection.mode == Protection::Mode::kOnlyClass && !labels.IsClass(protection.label)) {
    Fail(where, "protect_label " + std::to_string(protection.label) + " is not a class");
  }
}

PixelSet OpPixels(const FrameAnnotation& annotation, const LabelOp& op, LabelOpInputs& inputs) {
  const cv::Size size = annotation.labels.size();
  switch (op.kind) {
    case LabelOp::Kind::kBrush:
    case LabelOp::Kind::kErase:
      return StrokePixels(size, op.points, op.radius);
    case LabelOp::Kind::kTake:
      return op.polygon ? PolygonPixels(size, op.points) : StrokePixels(size, op.points, op.radius);
    case LabelOp::Kind::kPolygon:
      return PolygonPixels(size, op.points);
    case LabelOp::Kind::kSuperpixel:
      return SuperpixelPixels(inputs.Superpixels(op.scale), op.points);
    case LabelOp::Kind::kFlood:
      if (op.points.empty()) return {};
      return FloodPixels(annotation.labels, {static_cast<int>(std::lround(op.points[0].x)),
                                             static_cast<int>(std::lround(op.points[0].y))});
    case LabelOp::Kind::kUndo:
    case LabelOp::Kind::kRedo:
      return {};
  }
  return {};
}

LabelEdit ComputeEdit(const FrameAnnotation& annotation, const LabelOp& op, const LabelSet& labels,
                      LabelOpInputs& inputs) {
  LabelEdit edit;
  if (op.is_history()) return edit;
  const int void_id = labels.has_void() ? labels.void_id() : 255;
  PixelSet pixels =
      Protect(OpPixels(annotation, op, inputs), annotation.labels, op.protection, void_id);
  if (op.kind == LabelOp::Kind::kTake) {
    const cv::Mat* source = inputs.Source(op.source);
    if (source == nullptr) throw Error("this frame has no " + op.source + " labels to take from");
    edit.labels = ImagePatch::CopyFrom(annotation.labels, pixels, *source);
    // Instances are not taken: the taken pixels of countable classes have none yet.
    edit.instances = ImagePatch::Fill(annotation.instances, std::move(pixels), 0);
    return edit;
  }
  const int label = op.kind == LabelOp::Kind::kErase ? void_id : op.label;
  const bool countable = labels.IsClass(label) && labels.at(label).countable;
  edit.labels = ImagePatch::Fill(annotation.labels, pixels, static_cast<std::uint16_t>(label));
  edit.instances = ImagePatch::Fill(annotation.instances, std::move(pixels),
                                    static_cast<std::uint16_t>(countable ? op.instance : 0));
  return edit;
}

}  // namespace semap
