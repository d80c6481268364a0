#include "image_compare.h"

#include <cstdlib>
#include <opencv2/core.hpp>
#include <sstream>

#include "io/image_io.h"

namespace semap::render_testing {
namespace fs = std::filesystem;

Comparison CompareImages(const cv::Mat& rendered, const cv::Mat& baseline) {
  Comparison c;
  if (rendered.size() != baseline.size() || rendered.type() != baseline.type()) return c;
  c.same_size = true;
  cv::Mat absdiff;
  cv::absdiff(rendered, baseline, absdiff);
  const cv::Scalar channel_means = cv::mean(absdiff);
  c.mean_difference = 0;
  for (int i = 0; i < absdiff.channels(); ++i) c.mean_difference += channel_means[i];
  c.mean_difference /= absdiff.channels();
  std::vector<cv::Mat> channels;
  cv::split(absdiff, channels);
  cv::Mat per_pixel = channels[0];
  for (size_t i = 1; i < channels.size(); ++i) per_pixel = cv::max(per_pixel, channels[i]);
  double max_value = 0;
  cv::minMaxLoc(per_pixel, nullptr, &max_value);
  c.max_channel_difference = max_value;
  const cv::Mat differs = per_pixel > kChannelTolerance;
  c.differing_fraction = cv::countNonZero(differs) / static_cast<double>(per_pixel.total());
  c.difference = rendered * 0.3;
  c.difference.setTo(cv::Scalar(0, 0, 255), differs);
  return c;
}

std::string CheckAgainstBaseline(const cv::Mat& rendered, const std::string& name) {
  const fs::path baseline = fs::path(SEMAP_RENDER_BASELINE_DIR) / (name + ".png");
  const char* update = std::getenv("SEMAP_UPDATE_BASELINES");
  if (update != nullptr && std::string(update) == "1") {
    WriteImage(baseline, rendered, 9);
    return "";
  }
  const fs::path out_dir = fs::temp_directory_path() / "semap-render-tests";
  std::ostringstream message;
  if (!fs::exists(baseline)) {
    WriteImage(out_dir / (name + "_rendered.png"), rendered);
    message << "no baseline " << baseline << "; rendered image in " << out_dir
            << " (SEMAP_UPDATE_BASELINES=1 writes the baselines)";
    return message.str();
  }
  const Comparison c = CompareImages(rendered, ReadImage(baseline, ImageMode::kColor));
  if (c.matches()) return "";
  WriteImage(out_dir / (name + "_rendered.png"), rendered);
  if (c.same_size) WriteImage(out_dir / (name + "_diff.png"), c.difference);
  message << name << " differs from " << baseline << ": "
          << (c.same_size ? std::to_string(100 * c.differing_fraction) + " % of pixels beyond " +
                                std::to_string(kChannelTolerance) + " levels (max " +
                                std::to_string(c.max_channel_difference) + "), mean difference " +
                                std::to_string(c.mean_difference) + " levels"
                          : std::string("different size"))
          << "; rendered and difference images in " << out_dir;
  return message.str();
}

}  // namespace semap::render_testing
