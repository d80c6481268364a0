// Annotation efficiency, measured as interactive-segmentation papers do: a simulated annotator
// labels each image of a folder (CamVid val) through the annotation session, one click at a
// time, and the pixel agreement with the ground truth is recorded after every click.
//
// A click goes to the point of largest remaining error: the pixel farthest inside the largest
// 4-connected region where the labels differ from the (non-void) ground truth. With the
// superpixel tool it fills the medium superpixel there with that superpixel's majority
// ground-truth class; with the brush, a 20-pixel dab (radius 10) with the dab's majority class.
// A click that changes nothing (the majority is already there) marks its region as done, as a
// person would move on. Each image starts empty or from a prediction (`semap label --crf pn`).
//
//   semap_bench_annotator --images DIR --gt DIR [--prediction DIR] [--clicks 150]
//                         [--labelset camvid11] [--scripts DIR]
// Prints JSON: per mode the pooled agreement against clicks and the clicks each image needed to
// reach 90 % and 95 %. --scripts writes every image's clicks as an annotation script.

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/label_image.h"
#include "ui/workspace/annotation_session.h"

namespace {

namespace fs = std::filesystem;
using semap::LabelOp;

// The point of largest remaining error, or nullopt when nothing is left to fix.
std::optional<cv::Point> NextClick(const cv::Mat& labels, const cv::Mat& gt, const cv::Mat& done,
                                   int void_id) {
  const cv::Mat error = (labels != gt) & (gt != void_id) & (done == 0);
  if (cv::countNonZero(error) == 0) return std::nullopt;
  cv::Mat components, stats, centroids;
  const int n = cv::connectedComponentsWithStats(error, components, stats, centroids, 4);
  int largest = 1;
  for (int c = 2; c < n; ++c) {
    if (stats.at<int>(c, cv::CC_STAT_AREA) > stats.at<int>(largest, cv::CC_STAT_AREA)) largest = c;
  }
  cv::Mat region = components == largest, distance;
  cv::copyMakeBorder(region, region, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
  cv::distanceTransform(region, distance, cv::DIST_L2, 3);
  cv::Point at;
  cv::minMaxLoc(distance, nullptr, nullptr, nullptr, &at);
  return cv::Point(at.x - 1, at.y - 1);
}

int Majority(const cv::Mat& gt, const cv::Mat& mask, int void_id, int classes) {
  std::vector<int> counts(classes, 0);
  for (int y = 0; y < gt.rows; ++y) {
    const auto* g = gt.ptr<std::uint8_t>(y);
    const auto* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < gt.cols; ++x) {
      if (m[x] && g[x] != void_id && g[x] < classes) ++counts[g[x]];
    }
  }
  const auto best = std::max_element(counts.begin(), counts.end());
  return *best > 0 ? static_cast<int>(best - counts.begin()) : -1;
}

struct Run {
  std::vector<std::int64_t> correct;  ///< after 0, 1, ... clicks
  std::int64_t pixels = 0;            ///< non-void ground truth
  nlohmann::json ops = nlohmann::json::array();
};

Run Annotate(semap::ui::AnnotationSession& session, int frame, const cv::Mat& gt, bool superpixel,
             int clicks) {
  const semap::LabelSet& labels = session.labels();
  const int void_id = labels.void_id();
  session.Open(frame);
  Run run;
  run.pixels = cv::countNonZero(gt != void_id);
  cv::Mat done(gt.size(), CV_8UC1, cv::Scalar(0));
  auto correct = [&] {
    return static_cast<std::int64_t>(
        cv::countNonZero((session.annotation().labels == gt) & (gt != void_id)));
  };
  run.correct.push_back(correct());
  for (int k = 0; k < clicks; ++k) {
    std::optional<cv::Point> at;
    LabelOp op;
    cv::Mat area;
    // Regions where a click does not help are set aside until one does.
    while ((at = NextClick(session.annotation().labels, gt, done, void_id))) {
      op = LabelOp();
      op.points = {cv::Point2d(at->x, at->y)};
      if (superpixel) {
        op.kind = LabelOp::Kind::kSuperpixel;
        op.scale = semap::SuperpixelScale::kMedium;
        const cv::Mat& ids = session.Superpixels(op.scale);
        area = ids == ids.at<int>(*at);
      } else {
        op.kind = LabelOp::Kind::kBrush;
        op.radius = 10;
        area = semap::PixelMask(gt.size(),
                                semap::BrushPixels(gt.size(), op.points[0], op.points[0], 10));
      }
      op.label = Majority(gt, area, void_id, labels.num_classes());
      const bool changes =
          op.label >= 0 && cv::countNonZero(area & (session.annotation().labels != op.label)) > 0;
      if (changes) break;
      // Nothing to gain here: the region of the error under the click is done.
      cv::Mat error = (session.annotation().labels != gt) & (gt != void_id) & (done == 0), region;
      cv::Mat components;
      cv::connectedComponents(error, components, 4);
      done.setTo(255, components == components.at<int>(*at));
    }
    if (!at) {  // nothing left: the agreement stays
      run.correct.push_back(run.correct.back());
      continue;
    }
    session.Apply(op);
    run.ops.push_back(op.ToJson());
    run.correct.push_back(correct());
  }
  return run;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::map<std::string, std::string> args = {{"--clicks", "150"}, {"--labelset", "camvid11"}};
    for (int i = 1; i + 1 < argc; i += 2) args[argv[i]] = argv[i + 1];
    if (!args.count("--images") || !args.count("--gt")) {
      throw semap::Error(
          "usage: --images DIR --gt DIR [--prediction DIR] [--clicks N] [--scripts DIR]");
    }
    const int clicks = std::stoi(args["--clicks"]);
    const fs::path work =
        fs::temp_directory_path() / ("semap-annotator-" + std::to_string(getpid()));
    semap::ui::AnnotationSetup setup = semap::ui::MakeAnnotationSetup(
        args["--images"], args["--labelset"], "empty", work, args["--gt"], args["--prediction"]);
    setup.autosave_ms = 0;
    const int n = static_cast<int>(setup.frames.size());
    std::vector<std::string> modes = {"superpixel, from empty", "brush 20 px, from empty"};
    if (args.count("--prediction")) {
      modes.insert(modes.end(), {"superpixel, from prediction", "brush 20 px, from prediction"});
    }
    nlohmann::json out = {{"images", n}, {"clicks", clicks}, {"modes", nlohmann::json::object()}};
    for (const std::string& mode : modes) {
      const bool superpixel = mode.starts_with("superpixel");
      const bool from_prediction = mode.ends_with("prediction");
      semap::ui::AnnotationSetup mode_setup = setup;
      mode_setup.from = from_prediction ? "prediction" : "empty";
      mode_setup.project = work / std::to_string(std::hash<std::string>()(mode));
      semap::ui::AnnotationSession session(std::move(mode_setup));
      std::vector<std::int64_t> pooled(clicks + 1, 0);
      std::int64_t pixels = 0;
      std::vector<int> to90, to95;
      nlohmann::json scripts = nlohmann::json::array();
      for (int i = 0; i < n; ++i) {
        const cv::Mat gt = semap::ReadLabelImage(*setup.frames[i].ground_truth, session.labels());
        const Run run = Annotate(session, i, gt, superpixel, clicks);
        session.DiscardChanges();
        pixels += run.pixels;
        int reach90 = clicks + 1, reach95 = clicks + 1;
        for (int k = 0; k <= clicks; ++k) {
          pooled[k] += run.correct[k];
          const double agreement =
              static_cast<double>(run.correct[k]) / std::max<std::int64_t>(1, run.pixels);
          if (agreement >= 0.90) reach90 = std::min(reach90, k);
          if (agreement >= 0.95) reach95 = std::min(reach95, k);
        }
        to90.push_back(reach90);
        to95.push_back(reach95);
        scripts.push_back({{"frame", setup.frames[i].stem},
                           {"from", from_prediction ? "prediction" : "empty"},
                           {"ops", run.ops}});
        std::fprintf(stderr, "%s: %d/%d\r", mode.c_str(), i + 1, n);
      }
      std::fprintf(stderr, "\n");
      nlohmann::json curve = nlohmann::json::object();
      int pooled90 = -1, pooled95 = -1;
      for (int k = 0; k <= clicks; ++k) {
        const double a = 100.0 * pooled[k] / std::max<std::int64_t>(1, pixels);
        if (pooled90 < 0 && a >= 90) pooled90 = k;
        if (pooled95 < 0 && a >= 95) pooled95 = k;
        if (k <= 5 || k % 5 == 0) curve[std::to_string(k)] = std::round(a * 10) / 10;
      }
      const auto median = [](std::vector<int> v) {
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
      };
      const auto reached = [&](const std::vector<int>& v) {
        return std::count_if(v.begin(), v.end(), [&](int c) { return c <= clicks; });
      };
      out["modes"][mode] = {
          {"agreement_pct_after_clicks", curve}, {"pooled_clicks_to_90", pooled90},
          {"pooled_clicks_to_95", pooled95},     {"median_clicks_to_90", median(to90)},
          {"median_clicks_to_95", median(to95)}, {"images_reaching_90", reached(to90)},
          {"images_reaching_95", reached(to95)}};
      if (args.count("--scripts")) {
        const nlohmann::json script = {
            {"format", "semap-annotation-script"}, {"version", 1}, {"frames", scripts}};
        std::string file = mode;
        std::replace_if(
            file.begin(), file.end(),
            [](char c) { return !std::isalnum(static_cast<unsigned char>(c)); }, '_');
        semap::WriteTextFileAtomically(fs::path(args["--scripts"]) / (file + ".json"),
                                       script.dump() + "\n");
      }
    }
    std::error_code ec;
    fs::remove_all(work, ec);
    std::printf("%s\n", out.dump(2).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "semap_bench_annotator: %s\n", e.what());
    return 1;
  }
  return 0;
}
