#include "ui/workspace/annotation_script.h"

#include <map>

#include "core/error.h"
#include "io/image_io.h"
#include "io/json_fields.h"

namespace semap::ui {

std::vector<ScriptFrame> ParseAnnotationScript(const nlohmann::json& script,
                                               const AnnotationSession& session,
                                               const std::string& source) {
  if (!json::Has(script, "format", "semap-annotation-script")) {
    throw Error(source, "is not an annotation script (\"format\": \"semap-annotation-script\")");
  }
  if (!json::Has(script, "version", 1)) throw Error(source, "annotation script version must be 1");
  const auto frames = script.find("frames");
  if (frames == script.end() || !frames->is_array()) throw Error(source, "has no \"frames\" array");
  std::vector<ScriptFrame> parsed;
  for (size_t f = 0; f < frames->size(); ++f) {
    const nlohmann::json& entry = (*frames)[f];
    const std::string at = source + ": frames[" + std::to_string(f) + "]";
    if (!entry.is_object() || !entry.contains("frame")) throw Error(at, "has no \"frame\"");
    ScriptFrame frame;
    const nlohmann::json& id = entry["frame"];
    if (id.is_string()) {
      frame.index = session.IndexOf(id.get<std::string>());
    } else if (id.is_number_integer()) {
      frame.index = id.get<int>();
      if (frame.index < 0 || frame.index >= session.num_frames()) frame.index = -1;
    } else {
      throw Error(at, "\"frame\" must be an image stem or a frame index");
    }
    if (frame.index < 0) throw Error(at, "frame " + id.dump() + " is not one of the frames");
    const std::string stem = session.frame_info(frame.index).stem;
    const std::string where = source + ": frame " + stem;
    frame.from = json::StringOr(entry, "from", "", where);
    if (!frame.from.empty() && frame.from != "empty" && frame.from != "prediction" &&
        frame.from != "gt") {
      throw Error(where, "\"from\" must be empty, prediction or gt");
    }
    const AnnotatedFrame& info = session.frame_info(frame.index);
    const auto has = [&](const std::string& name) {
      return name == "prediction" ? info.prediction.has_value() : info.ground_truth.has_value();
    };
    if (!frame.from.empty() && frame.from != "empty" && !has(frame.from)) {
      throw Error(where, "has no " + frame.from + " labels to start from");
    }
    const cv::Size size = ReadImageSize(info.image);
    const auto ops = entry.find("ops");
    if (ops == entry.end() || !ops->is_array()) throw Error(where, "has no \"ops\" array");
    for (size_t k = 0; k < ops->size(); ++k) {
      const std::string op_where = where + ", op " + std::to_string(k);
      LabelOp op = LabelOp::FromJson((*ops)[k], op_where);
      op.Check(size, session.labels(), op_where);
      if (op.kind == LabelOp::Kind::kTake && !has(op.source)) {
        throw Error(op_where, "takes from " + op.source + " labels the frame does not have");
      }
      frame.ops.push_back(std::move(op));
    }
    parsed.push_back(std::move(frame));
  }
  return parsed;
}

int RunAnnotationScript(const std::vector<ScriptFrame>& frames, AnnotationSession& session,
                        const std::filesystem::path& out) {
  // Results in memory first: nothing is written unless every frame ran.
  std::map<int, FrameAnnotation> results;
  const std::string start = "empty";
  for (const ScriptFrame& frame : frames) {
    session.SetStart(frame.from.empty() ? start : frame.from);
    if (!session.Open(frame.index)) {
      throw Error(session.store().layout().AnnotationsDir(), "could not save the previous frame");
    }
    for (const LabelOp& op : frame.ops) session.Apply(op);
    results[frame.index] = {session.annotation().labels.clone(),
                            session.annotation().instances.clone()};
    if (out.empty()) {
      std::string error;
      if (!session.Save(&error)) throw Error(error);
    }
  }
  if (!out.empty()) {
    for (const auto& [index, annotation] : results) {
      WriteLabelExport(annotation, session.labels(), out, session.frame_info(index).stem);
    }
  }
  return static_cast<int>(results.size());
}

}  // namespace semap::ui
