#pragma once
// Annotation scripts (`semap annotate SOURCE --script ops.json`): the labelling tools' ops run
// on the annotation session with no window, for batch corrections and automated checks.
//
//   {"format": "semap-annotation-script", "version": 1,
//    "frames": [{"frame": "0001TP_008550" | 12, "from": "empty" | "prediction" | "gt",
//                "ops": [LabelOp JSON (edit/label_ops.h), ...]}]}
//
// `frame` is an image stem or a frame index; `from` (default: the session's) is what the frame
// starts from. The whole script is checked before anything runs: an unknown op, a label outside
// the set, a point outside the image, a take from a source the frame lacks or an unknown frame
// is an error naming the frame and the op's index, and nothing is written.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "edit/label_ops.h"
#include "ui/workspace/annotation_session.h"

namespace semap::ui {

struct ScriptFrame {
  int index = 0;  ///< into the session's frames
  std::string from;
  std::vector<LabelOp> ops;
};

/// Parses and checks a script against the session's frames and label set. Throws semap::Error
/// naming `source` (the file), the frame and the op.
std::vector<ScriptFrame> ParseAnnotationScript(const nlohmann::json& script,
                                               const AnnotationSession& session,
                                               const std::string& source);

/// Runs the frames' ops on the session. With `out`, writes each frame's result there
/// (edit/annotation_store.h WriteLabelExport) and leaves the project untouched; without,
/// saves them into the session's project. Returns the frames done.
int RunAnnotationScript(const std::vector<ScriptFrame>& frames, AnnotationSession& session,
                        const std::filesystem::path& out);

}  // namespace semap::ui
