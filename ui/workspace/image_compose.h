#pragma once
// The image view's pixels, composed without any GUI so that the viewer, `semap render --view
// image` and the tests share them: the left or right image, a label overlay or a depth colour
// map at an opacity, or ground truth and prediction stacked for comparison.

#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>

#include "core/label_set.h"
#include "io/json_fields.h"
#include "ui/workspace/scene_model.h"

namespace semap::ui {

enum class ImageSide { kLeft, kRight };
enum class ImageOverlay { kNone, kLabels, kDepth };
enum class OverlaySource { kGroundTruth, kPrediction };

/// The names the command line, the settings and the view's menus use.
inline constexpr json::Names kImageSideNames{std::to_array<json::Named<ImageSide>>(
    {{ImageSide::kLeft, "left"}, {ImageSide::kRight, "right"}})};
inline constexpr json::Names kImageOverlayNames{
    std::to_array<json::Named<ImageOverlay>>({{ImageOverlay::kNone, "none"},
                                              {ImageOverlay::kLabels, "labels"},
                                              {ImageOverlay::kDepth, "depth"}})};
inline constexpr json::Names kOverlaySourceNames{std::to_array<json::Named<OverlaySource>>(
    {{OverlaySource::kGroundTruth, "gt"}, {OverlaySource::kPrediction, "pred"}})};

struct ImageViewOptions {
  ImageSide side = ImageSide::kLeft;
  ImageOverlay overlay = ImageOverlay::kLabels;
  OverlaySource source = OverlaySource::kGroundTruth;
  double opacity = 0.5;  ///< of the overlay over the image, 0..1
  /// Depth mapped to the end of the colour map, metres.
  double max_depth_m = 50;
  /// Ground truth above, prediction below (of the chosen overlay), each over the image; for
  /// labels a third panel below them, the error map (green right, red wrong).
  bool side_by_side = false;
};

/// CV_32FC1 metres to BGR through the turbo colour map (near = blue, far = red); pixels
/// without depth (0, NaN) are black.
cv::Mat DepthColorMap(const cv::Mat& depth, double max_depth_m);

/// Writes `text` at the top left of `image`, white with a black outline, sized to the image.
void Caption(cv::Mat& image, const std::string& text);

/// Composes the view. Overlays exist for the left image only (labels and depth are of the left
/// camera): the right image with an overlay chosen carries a caption saying so, and the ground
/// truth / prediction comparison always shows the left image. The depth overlay carries its
/// colour bar (0 to max_depth_m) at the bottom right. A missing overlay leaves the image as it
/// is.
cv::Mat ComposeImage(const FrameImages& frame, const LabelSet& labels,
                     const ImageViewOptions& options);

/// Panels stacked in the view: 1, or with side_by_side ground truth and prediction (2), and the
/// error map for labels (3).
int ComparisonPanels(const ImageViewOptions& options);

/// The frame pixel under composite pixel (x, y), or nullopt outside the image.
std::optional<cv::Point> FramePixel(const cv::Point& composite, const cv::Size& frame_size,
                                    const ImageViewOptions& options);

/// What is known at pixel (u, v) of the frame: class (ground truth, prediction), depth,
/// coordinates and frame, as one line of text.
std::string DescribePixel(const FrameImages& frame, const LabelSet& labels, const cv::Point& uv);

}  // namespace semap::ui
