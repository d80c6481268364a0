#include "ui/workspace/image_compose.h"

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "io/label_image.h"

namespace semap::ui {

namespace {

cv::Mat ToBgr(const cv::Mat& image) {
  if (image.channels() == 3) return image.clone();
  cv::Mat bgr;
  cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

// `base` with `overlay` blended in where `mask` is set.
cv::Mat Blend(const cv::Mat& base, const cv::Mat& overlay, const cv::Mat& mask, double opacity) {
  cv::Mat blended;
  cv::addWeighted(base, 1 - opacity, overlay, opacity, 0, blended);
  cv::Mat out = base.clone();
  blended.copyTo(out, mask);
  return out;
}

// The depth colour map's scale, bottom right: the ramp from 0 to max_depth_m, with both ends
// written under it.
void DrawDepthBar(cv::Mat& image, double max_depth_m) {
  const int width = std::min(240, image.cols / 3), height = std::max(6, image.rows / 40);
  const double scale = std::max(0.3, image.rows / 900.0);
  const int text_height = static_cast<int>(24 * scale) + 4, margin = 6;
  if (width < 20 || image.rows < height + text_height + 2 * margin) return;
  const cv::Rect bar(image.cols - width - margin, image.rows - height - text_height - margin, width,
                     height);
  cv::Mat ramp(1, width, CV_32FC1);
  for (int x = 0; x < width; ++x) {
    ramp.at<float>(x) = static_cast<float>(max_depth_m * (x + 0.5) / width);
  }
  cv::Mat colored = DepthColorMap(ramp, max_depth_m);
  cv::resize(colored, colored, bar.size(), 0, 0, cv::INTER_NEAREST);
  colored.copyTo(image(bar));
  cv::rectangle(image, bar, cv::Scalar(255, 255, 255), 1);
  char far[32];
  std::snprintf(far, sizeof(far), "%g m", max_depth_m);
  const int baseline_y = bar.br().y + text_height - 4;
  int unused = 0;
  const int far_width = cv::getTextSize(far, cv::FONT_HERSHEY_SIMPLEX, scale, 3, &unused).width;
  for (const auto& [text, x] : {std::pair<std::string, int>{"0", bar.x},
                                std::pair<std::string, int>{far, bar.br().x - far_width}}) {
    cv::putText(image, text, {x, baseline_y}, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0),
                3, cv::LINE_AA);
    cv::putText(image, text, {x, baseline_y}, cv::FONT_HERSHEY_SIMPLEX, scale,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
}

// Where the prediction agrees with the ground truth: the image darkened, green where right, red
// where wrong, untouched where the ground truth is void or either is missing.
cv::Mat ErrorPanel(const FrameImages& frame, const LabelSet& labels) {
  cv::Mat out = ToBgr(frame.left) * 0.5;
  const cv::Mat &gt = frame.gt_labels, &pred = frame.pred_labels;
  if (gt.empty() || pred.empty() || gt.size() != out.size() || pred.size() != out.size()) {
    return out;
  }
  cv::Mat scored = cv::Mat::ones(gt.size(), CV_8UC1);
  if (labels.has_void()) scored = gt != labels.void_id();
  const cv::Mat right = scored & (gt == pred), wrong = scored & (gt != pred);
  out.setTo(cv::Scalar(60, 170, 60), right);
  out.setTo(cv::Scalar(40, 40, 230), wrong);
  return out;
}

cv::Mat Panel(const FrameImages& frame, const LabelSet& labels, const ImageViewOptions& options,
              OverlaySource source) {
  const bool right = options.side == ImageSide::kRight && !frame.right.empty();
  cv::Mat base = ToBgr(right ? frame.right : frame.left);
  if (right || options.overlay == ImageOverlay::kNone) return base;
  if (options.overlay == ImageOverlay::kLabels) {
    const cv::Mat& ids =
        source == OverlaySource::kGroundTruth ? frame.gt_labels : frame.pred_labels;
    if (ids.empty() || ids.size() != base.size()) return base;
    cv::Mat mask = cv::Mat::ones(ids.size(), CV_8UC1);
    if (labels.has_void()) mask = ids != labels.void_id();
    return Blend(base, ColorizeLabels(ids, labels), mask, options.opacity);
  }
  const cv::Mat& depth = source == OverlaySource::kGroundTruth ? frame.gt_depth : frame.pred_depth;
  if (depth.empty() || depth.size() != base.size()) return base;
  const cv::Mat mask = depth > 0;  // NaN compares false
  cv::Mat out = Blend(base, DepthColorMap(depth, options.max_depth_m), mask, options.opacity);
  DrawDepthBar(out, options.max_depth_m);
  return out;
}

}  // namespace

void Caption(cv::Mat& image, const std::string& text) {
  const double scale = std::max(0.5, image.rows / 500.0);
  cv::putText(image, text, {10, static_cast<int>(30 * scale)}, cv::FONT_HERSHEY_SIMPLEX, scale,
              cv::Scalar(0, 0, 0), 4, cv::LINE_AA);
  cv::putText(image, text, {10, static_cast<int>(30 * scale)}, cv::FONT_HERSHEY_SIMPLEX, scale,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

cv::Mat DepthColorMap(const cv::Mat& depth, double max_depth_m) {
  cv::Mat scaled;
  depth.convertTo(scaled, CV_8UC1, 255.0 / max_depth_m);  // saturates beyond max_depth_m
  cv::Mat colored;
  cv::applyColorMap(scaled, colored, cv::COLORMAP_TURBO);
  const cv::Mat valid = depth > 0;
  cv::Mat out = cv::Mat::zeros(depth.size(), CV_8UC3);
  colored.copyTo(out, valid);
  return out;
}

cv::Mat ComposeImage(const FrameImages& frame, const LabelSet& labels,
                     const ImageViewOptions& options) {
  if (frame.left.empty()) return {};
  const bool right = options.side == ImageSide::kRight && !frame.right.empty();
  if (!options.side_by_side) {
    cv::Mat out = Panel(frame, labels, options, options.source);
    // The overlays are of the left camera: say so rather than drop them silently.
    if (right && options.overlay != ImageOverlay::kNone) {
      Caption(out, std::string("right camera: the ") + kImageOverlayNames.Name(options.overlay) +
                       " overlay is of the left camera");
    }
    return out;
  }
  // A comparison of ground truth and prediction is of the left camera, whichever side is
  // chosen.
  ImageViewOptions left = options;
  left.side = ImageSide::kLeft;
  cv::Mat top = Panel(frame, labels, left, OverlaySource::kGroundTruth);
  cv::Mat bottom = Panel(frame, labels, left, OverlaySource::kPrediction);
  const bool labels_overlay = options.overlay == ImageOverlay::kLabels;
  const bool has_prediction = options.overlay != ImageOverlay::kNone &&
                              !(labels_overlay ? frame.pred_labels : frame.pred_depth).empty();
  const std::string camera = right ? " (left camera)" : "";
  Caption(top, "ground truth" + camera);
  Caption(bottom, (has_prediction ? "prediction" : "prediction (none for this frame)") + camera);
  cv::Mat out;
  cv::vconcat(top, bottom, out);
  if (labels_overlay) {
    cv::Mat errors = ErrorPanel(frame, labels);
    Caption(errors, has_prediction && !frame.gt_labels.empty()
                        ? "errors in red" + camera
                        : "errors (need ground truth and a prediction)" + camera);
    cv::vconcat(out, errors, out);
  }
  return out;
}

int ComparisonPanels(const ImageViewOptions& options) {
  if (!options.side_by_side) return 1;
  return options.overlay == ImageOverlay::kLabels ? 3 : 2;
}

std::optional<cv::Point> FramePixel(const cv::Point& composite, const cv::Size& frame_size,
                                    const ImageViewOptions& options) {
  const int panels = ComparisonPanels(options);
  if (composite.x < 0 || composite.y < 0 || composite.x >= frame_size.width ||
      composite.y >= panels * frame_size.height) {
    return std::nullopt;
  }
  return cv::Point(composite.x, composite.y % frame_size.height);
}

std::string DescribePixel(const FrameImages& frame, const LabelSet& labels, const cv::Point& uv) {
  std::ostringstream out;
  out << "frame " << frame.index << ", pixel (" << uv.x << ", " << uv.y << ")";
  const auto class_name = [&](const cv::Mat& ids) {
    const int id = ids.at<uint8_t>(uv);
    return labels.IsClass(id) || (labels.has_void() && id == labels.void_id())
               ? labels.at(id).name
               : "id " + std::to_string(id);
  };
  const cv::Rect bounds({0, 0}, frame.left.size());
  if (!bounds.contains(uv)) return out.str();
  if (!frame.gt_labels.empty()) out << ", ground truth: " << class_name(frame.gt_labels);
  if (!frame.pred_labels.empty()) out << ", predicted: " << class_name(frame.pred_labels);
  const auto depth = [&](const cv::Mat& d) {
    const float z = d.at<float>(uv);
    std::ostringstream text;
    text.precision(3);
    if (z > 0) {
      text << z << " m";
    } else {
      text << "none";
    }
    return text.str();
  };
  if (!frame.gt_depth.empty()) out << ", depth (ground truth): " << depth(frame.gt_depth);
  if (!frame.pred_depth.empty()) out << ", depth (stereo): " << depth(frame.pred_depth);
  return out.str();
}

}  // namespace semap::ui
