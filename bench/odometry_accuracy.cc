// Odometry accuracy on a long synthetic drive along the real KITTI 00 trajectory: the street is
// generated around ../shared/data/kitti00-poses/00.txt and rendered on the fly (nothing is
// written), then tracked with windowed bundle adjustment and with frame-to-frame PnP alone.
// Prints one JSON document (the docs/results.md table is made from it).
//
//   semap_bench_odometry_accuracy [--frames 1000] [--poses ../shared/data/kitti00-poses/00.txt]

#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <thread>

#include "eval/odometry_metrics.h"
#include "odometry/visual_odometry.h"
#include "synth/sequence.h"

using namespace semap;

int main(int argc, char** argv) {
  int frames = 1000;
  std::string poses = "../shared/data/kitti00-poses/00.txt";
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--frames") == 0) frames = std::atoi(argv[i + 1]);
    if (std::strcmp(argv[i], "--poses") == 0) poses = argv[i + 1];
  }
  SynthOptions options;
  options.frames = frames;
  options.trajectory = poses;
  try {
    const SynthSequence sequence(options);
    const int n = sequence.num_frames();
    std::vector<Pose> truth;
    for (int i = 0; i < n; ++i) truth.push_back(sequence.WorldFromLeft(i));
    OdometryOptions with_ba, frame_to_frame;
    frame_to_frame.bundle_adjustment = false;
    StereoOdometry ba(options.Rig(), with_ba, truth[0]);
    StereoOdometry f2f(options.Rig(), frame_to_frame, truth[0]);
    double ms_ba = 0, ms_f2f = 0;
    int lost_ba = 0, lost_f2f = 0;
    for (int i = 0; i < n; ++i) {
      const auto views = sequence.Render(i);
      cv::Mat left, right;
      cv::cvtColor(views.left.color, left, cv::COLOR_BGR2GRAY);
      cv::cvtColor(views.right.color, right, cv::COLOR_BGR2GRAY);
      // The two trackers run side by side, one core each.
      OdometryFrameResult r_ba, r_f2f;
      std::thread t([&] { r_f2f = f2f.Track(left, right); });
      r_ba = ba.Track(left, right);
      t.join();
      ms_ba += r_ba.ms;
      ms_f2f += r_f2f.ms;
      lost_ba += r_ba.status == TrackingStatus::kLost;
      lost_f2f += r_f2f.status == TrackingStatus::kLost;
      if (i % 100 == 0) std::fprintf(stderr, "frame %d/%d\n", i, n);
    }
    const nlohmann::json result = {
        {"frames", n},
        {"path_length_m", PathLength(truth)},
        {"windowed_ba",
         {{"metrics", EvaluateOdometry(truth, ba.trajectory()).ToJson()},
          {"ms_per_frame", ms_ba / n},
          {"lost", lost_ba}}},
        {"frame_to_frame",
         {{"metrics", EvaluateOdometry(truth, f2f.trajectory()).ToJson()},
          {"ms_per_frame", ms_f2f / n},
          {"lost", lost_f2f}}}};
    std::printf("%s\n", result.dump(2).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
