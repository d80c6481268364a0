#include "ui/workspace/mesh_coloring.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace semap::ui {

MeshColoring ParseMeshColoring(const std::string& word) {
  if (word == "label") return MeshColoring::kLabel;
  if (word == "rgb") return MeshColoring::kRgb;
  if (word == "height") return MeshColoring::kHeight;
  if (word == "confidence") return MeshColoring::kConfidence;
  throw Error("unknown mesh colouring \"" + word +
              "\" (expected label, rgb, height or confidence)");
}

const char* MeshColoringName(MeshColoring coloring) {
  switch (coloring) {
    case MeshColoring::kLabel:
      return "label";
    case MeshColoring::kRgb:
      return "rgb";
    case MeshColoring::kHeight:
      return "height";
    case MeshColoring::kConfidence:
      return "confidence";
  }
  return "?";
}

bool CanColor(const TriangleMesh& mesh, MeshColoring coloring,
              const std::vector<float>& face_confidence) {
  switch (coloring) {
    case MeshColoring::kLabel:
      return !mesh.face_labels.empty() && mesh.face_labels.size() == mesh.num_faces();
    case MeshColoring::kRgb:
      return !mesh.vertex_colors.empty() && mesh.vertex_colors.size() == mesh.num_vertices();
    case MeshColoring::kHeight:
      return true;
    case MeshColoring::kConfidence:
      return !face_confidence.empty() && face_confidence.size() == mesh.num_faces();
  }
  return false;
}

MeshColoring BestColoring(const TriangleMesh& mesh, MeshColoring requested,
                          const std::vector<float>& face_confidence) {
  if (CanColor(mesh, requested, face_confidence)) return requested;
  for (MeshColoring c : {MeshColoring::kLabel, MeshColoring::kRgb}) {
    if (CanColor(mesh, c)) return c;
  }
  return MeshColoring::kHeight;
}

namespace {

// One colour per value 0..255 of an OpenCV colour map, as RGB.
std::vector<Rgb> ColorMapTable(int map) {
  cv::Mat ramp(1, 256, CV_8UC1), colored;
  for (int i = 0; i < 256; ++i) ramp.at<uint8_t>(i) = static_cast<uint8_t>(i);
  cv::applyColorMap(ramp, colored, map);
  std::vector<Rgb> table(256);
  for (int i = 0; i < 256; ++i) {
    const cv::Vec3b bgr = colored.at<cv::Vec3b>(i);
    table[i] = {bgr[2], bgr[1], bgr[0]};
  }
  return table;
}

Rgb Sample(const std::vector<Rgb>& table, double t) {
  return table[std::clamp(static_cast<int>(t * 255 + 0.5), 0, 255)];
}

}  // namespace

Rgb TurboColor(double t) {
  static const std::vector<Rgb> table = ColorMapTable(cv::COLORMAP_TURBO);
  return Sample(table, t);
}

Rgb ConfidenceColor(double t) {
  static const std::vector<Rgb> table = ColorMapTable(cv::COLORMAP_PLASMA);
  return Sample(table, t);
}

std::vector<Rgb> LabelPalette(const LabelSet& labels) {
  std::vector<Rgb> palette(
      256, labels.has_void() ? labels.at(labels.void_id()).color : Rgb{128, 128, 128});
  for (const Label& label : labels.classes()) palette[label.id] = label.color;
  return palette;
}

MeshColors ColorMesh(const TriangleMesh& mesh, MeshColoring coloring, const LabelSet& labels,
                     const std::vector<float>& face_confidence) {
  SEMAP_CHECK(CanColor(mesh, coloring, face_confidence)) << MeshColoringName(coloring);
  MeshColors out;
  switch (coloring) {
    case MeshColoring::kLabel: {
      const std::vector<Rgb> palette = LabelPalette(labels);
      out.per_face = true;
      out.colors.reserve(mesh.num_faces());
      for (uint8_t id : mesh.face_labels) out.colors.push_back(palette[id]);
      break;
    }
    case MeshColoring::kRgb:
      out.colors = mesh.vertex_colors;
      break;
    case MeshColoring::kHeight: {
      // Height is -y (KITTI world: y points down), over the 1st..99th percentile so that a few
      // stray vertices do not flatten the ramp.
      std::vector<float> heights(mesh.num_vertices());
      for (size_t i = 0; i < heights.size(); ++i) heights[i] = -mesh.vertices[i].y();
      std::vector<float> sorted = heights;
      float low = 0, high = 1;
      if (!sorted.empty()) {
        const size_t lo = sorted.size() / 100, hi = sorted.size() - 1 - sorted.size() / 100;
        std::nth_element(sorted.begin(), sorted.begin() + lo, sorted.end());
        low = sorted[lo];
        std::nth_element(sorted.begin(), sorted.begin() + hi, sorted.end());
        high = sorted[hi];
      }
      const float range = std::max(high - low, 1e-3f);
      out.colors.reserve(heights.size());
      for (float h : heights) out.colors.push_back(TurboColor((h - low) / range));
      break;
    }
    case MeshColoring::kConfidence:
      out.per_face = true;
      out.colors.reserve(face_confidence.size());
      for (float c : face_confidence) out.colors.push_back(ConfidenceColor(c));
      break;
  }
  return out;
}

}  // namespace semap::ui
