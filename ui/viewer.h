#pragma once
// `semap view`: the desktop viewer's entry point. No Qt or VTK in this header; app/ includes it.

#include <string>

namespace semap::ui {

/// `semap annotate`: what to label (ui/workspace/annotation_session.h MakeAnnotationSetup).
struct LabellingOptions {
  bool on = false;
  std::string labelset;  ///< "" = the dataset's ground-truth set
  std::string from = "prediction";
  std::string project;                   ///< where the labels are kept; "" = the default
  std::string ground_truth, prediction;  ///< image folders: label images by stem
  /// 3D labelling: the mesh to label (ui/workspace/mesh_annotation.h MeshToLabel).
  std::string mesh;
  /// Label the 3D model instead of the frames.
  bool model = false;
};

struct ViewerOptions {
  std::string path;        ///< project folder, dataset or image folder to open; empty: none
  int frame = -1;          ///< frame to show first; -1: the first
  std::string tab;         ///< "image" or "overhead": the 2D view shown first
  std::string screenshot;  ///< when set: save the window to this PNG once drawn, then quit
  LabellingOptions labelling;
};

/// Runs the viewer until its window closes. Returns the application's exit code.
int RunViewer(int argc, char** argv, const ViewerOptions& options);

/// `semap annotate SOURCE --script FILE [--out DIR]`: runs an annotation script with no window
/// (ui/workspace/annotation_script.h); prints what it did. Throws semap::Error.
void RunAnnotationScriptCommand(const std::string& source, const LabellingOptions& labelling,
                                const std::string& script, const std::string& out);

/// `semap export-labels PROJECT --out DIR`: every saved hand labelling, with the frame list.
void RunExportLabels(const std::string& project, const std::string& out);

}  // namespace semap::ui
