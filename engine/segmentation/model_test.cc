#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/checksum.h"
#include "core/error.h"
#include "io/image_io.h"
#include "segmentation/segmentation_model.h"
#include "segmentation/training_set.h"
#include "testing.h"

namespace semap {
namespace {

using testing::ErrorOf;
using testing::ScratchDir;

// A toy street in camvid11 ids: sky (0) above, road (3) below, one car (8) on the road and a
// void (11) border row; textures differ by colour and noise.
TrainingImage ToyScene(uint32_t seed, int w = 96, int h = 64) {
  std::mt19937 rng(seed);
  TrainingImage t;
  t.image.create(h, w, CV_8UC3);
  t.labels.create(h, w, CV_8UC1);
  const int horizon = h / 2 + std::uniform_int_distribution<int>(-6, 6)(rng);
  const int cx = std::uniform_int_distribution<int>(10, w - 30)(rng);
  const int cy = horizon + 2;
  std::normal_distribution<double> noise(0, 12);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      cv::Vec3d c;
      uint8_t l;
      if (x >= cx && x < cx + 20 && y >= cy && y < cy + 12) {
        c = {90, 20, 120};
        l = 8;
      } else if (y < horizon) {
        c = {230, 180, 150};
        l = 0;
      } else {
        c = {110, 110, 110};
        l = 3;
      }
      if (y == h - 1) l = 11;
      for (int k = 0; k < 3; ++k) {
        t.image.at<cv::Vec3b>(y, x)[k] = cv::saturate_cast<uint8_t>(c[k] + noise(rng));
      }
      t.labels.at<uint8_t>(y, x) = l;
    }
  }
  t.source = "toy" + std::to_string(seed);
  return t;
}

SegmentationOptions SmallOptions() {
  SegmentationOptions o;
  o.num_textons = 16;
  o.texton_samples = 4000;
  o.pixels_per_image = 400;
  o.forest.num_trees = 3;
  o.forest.max_depth = 10;
  o.forest.tests_per_node = 50;
  o.forest.max_offset_cells = 8;
  return o;
}

TrainingSet ToySet(int n) {
  return {n, [](int i) { return ToyScene(100 + i); }};
}

// Toy scenes with a flat depth of 5 m as their depth cues.
TrainingSet ToySetWithDepth(int n) {
  return {n, [](int i) {
            TrainingImage t = ToyScene(i);
            DepthCues d;
            d.camera = {100, 100, 48, 32, 96, 64};
            d.depth_m = cv::Mat(t.image.size(), CV_32F, cv::Scalar(5));
            t.depth = d;
            return t;
          }};
}

const LabelSet& CamVid() {
  static const LabelSet labels = LabelSet::Load("camvid11");
  return labels;
}

TEST(SegmentationModel, LearnsToyScenes) {
  const SegmentationModel m =
      SegmentationModel::Train(ToySet(12), CamVid(), SmallOptions(), NullProgress());
  EXPECT_EQ(m.label_set(), "camvid11");
  EXPECT_EQ(m.num_classes(), 11);
  EXPECT_FALSE(m.uses_depth());
  int correct = 0, total = 0;
  for (int i = 0; i < 3; ++i) {
    const TrainingImage t = ToyScene(900 + i);
    const ClassScores s = Classify(m, t.image);
    ASSERT_EQ(s.width, t.image.cols);
    float sum = 0;
    for (float v : s.pixel(5, 5)) sum += v;
    EXPECT_NEAR(sum, 1.0F, 1e-4);
    const cv::Mat pred = ArgmaxLabels(s);
    for (int y = 0; y < t.labels.rows; ++y) {
      for (int x = 0; x < t.labels.cols; ++x) {
        if (t.labels.at<uint8_t>(y, x) == 11) continue;
        correct += pred.at<uint8_t>(y, x) == t.labels.at<uint8_t>(y, x);
        ++total;
      }
    }
  }
  // Measured 99.5 %; the misses are the car's boundary pixels.
  EXPECT_GT(correct, 0.97 * total);
}

// Saves `m` in `dir` and loads it back, expecting the same probabilities bit for bit and, when
// the loaded model is saved again, the same bytes.
SegmentationModel SaveAndLoad(const SegmentationModel& m, const std::filesystem::path& dir) {
  m.Save(dir / "m.semapseg");
  SegmentationModel loaded = SegmentationModel::Load(dir / "m.semapseg");
  const TrainingImage t = ToyScene(7);
  const ClassScores a = Classify(m, t.image), b = Classify(loaded, t.image);
  EXPECT_EQ(a.p.size(), b.p.size());
  EXPECT_EQ(0, std::memcmp(a.p.data(), b.p.data(), std::min(a.p.size(), b.p.size()) * 4));
  loaded.Save(dir / "again.semapseg");
  EXPECT_EQ(testing::ReadFile(dir / "m.semapseg"), testing::ReadFile(dir / "again.semapseg"));
  return loaded;
}

// A model file's bytes, edited, with the trailing checksum made to match again.
std::string WithRenewedChecksum(std::string b) {
  const uint64_t h = Fnv1a(std::string_view(b).substr(0, b.size() - 8));
  std::memcpy(b.data() + b.size() - 8, &h, 8);
  return b;
}

TEST(SegmentationModel, SaveLoadRoundTripIsBitIdentical) {
  ScratchDir dir;
  const SegmentationModel m =
      SegmentationModel::Train(ToySet(4), CamVid(), SmallOptions(), NullProgress());
  const SegmentationModel loaded = SaveAndLoad(m, dir.path());
  EXPECT_EQ(loaded.class_names(), m.class_names());
  EXPECT_EQ(loaded.info()["training"]["images"], 4);
}

TEST(SegmentationModel, BoundaryCostsFollowTheTrainingFrequencies) {
  ScratchDir dir;
  SegmentationModel::Train(ToySet(4), CamVid(), SmallOptions(), NullProgress())
      .Save(dir / "m.semapseg");
  const SegmentationModel m = SegmentationModel::Load(dir / "m.semapseg");
  const auto counts = m.info()["training"]["class_samples"].get<std::vector<double>>();
  ASSERT_EQ(counts.size(), 11U);
  double total = 0.0;
  for (const double c : counts) total += c;
  const std::vector<float> costs = m.BoundaryCosts(1.0);
  ASSERT_EQ(costs.size(), 11U);
  int rare = 0;
  for (int c = 0; c < 11; ++c) {
    // K f_c below 1: the share itself (exponent 1); classes without samples keep 1.
    const double share = 11.0 * counts[c] / total;
    const double expected = counts[c] == 0 ? 1.0 : std::min(1.0, share);
    EXPECT_NEAR(costs[c], expected, 1e-6) << m.class_names()[c];
    rare += counts[c] > 0 && share < 1.0;
  }
  EXPECT_GT(rare, 0);  // the toy scenes' small classes (the car) are rarer than average
  EXPECT_TRUE(m.BoundaryCosts(0.0).empty());
  const std::vector<float> half = m.BoundaryCosts(0.5);
  for (int c = 0; c < 11; ++c) EXPECT_NEAR(half[c], std::sqrt(costs[c]), 1e-6);
}

TEST(SegmentationModel, BadModelFilesAreErrors) {
  ScratchDir dir;
  const SegmentationModel m =
      SegmentationModel::Train(ToySet(2), CamVid(), SmallOptions(), NullProgress());
  m.Save(dir / "m.semapseg");
  const std::string bytes = testing::ReadFile(dir / "m.semapseg");
  for (const std::size_t keep :
       {std::size_t{4}, std::size_t{14}, std::size_t{200}, bytes.size() / 2, bytes.size() - 3}) {
    testing::WriteFile(dir / "cut.semapseg", bytes.substr(0, keep));
    const std::string e = ErrorOf([&] { SegmentationModel::Load(dir / "cut.semapseg"); });
    EXPECT_NE(e.find("cut.semapseg"), std::string::npos) << e;
    EXPECT_TRUE(e.find("truncated") != std::string::npos ||
                e.find("not a Semap segmentation model") != std::string::npos)
        << keep << ": " << e;
  }
  std::string other = bytes;
  other[8] = 4;  // version field
  testing::WriteFile(dir / "v4.semapseg", other);
  EXPECT_NE(ErrorOf([&] { SegmentationModel::Load(dir / "v4.semapseg"); }).find("version 4"),
            std::string::npos);
  other[8] = 3;  // a forest's header under the network's version
  testing::WriteFile(dir / "v3.semapseg", other);
  EXPECT_NE(ErrorOf([&] {
              SegmentationModel::Load(dir / "v3.semapseg");
            }).find("malformed segmentation model header"),
            std::string::npos);
  std::string flipped = bytes;
  flipped[bytes.size() - 20] ^= 0x40;
  testing::WriteFile(dir / "flip.semapseg", flipped);
  EXPECT_NE(ErrorOf([&] { SegmentationModel::Load(dir / "flip.semapseg"); }).find("corrupt"),
            std::string::npos);
  // An unknown label set is the model's problem, not resources/labels/nopenope.json's.
  std::string unknown = bytes;
  unknown.replace(unknown.find("camvid11"), 8, "nopenope");
  testing::WriteFile(dir / "nope.semapseg", unknown);
  EXPECT_NE(ErrorOf([&] {
              SegmentationModel::Load(dir / "nope.semapseg");
            }).find("nope.semapseg: segmentation model names the label set 'nopenope'"),
            std::string::npos);
  testing::WriteFile(dir / "text.semapseg", "hello");
  EXPECT_NE(ErrorOf([&] {
              SegmentationModel::Load(dir / "text.semapseg");
            }).find("not a Semap segmentation model"),
            std::string::npos);
}

// The fitted CRF parameters are saved in the header, come back exactly, and a bad value in a
// file is an error naming it.
TEST(SegmentationModel, FittedCrfParametersAreSavedAndChecked) {
  ScratchDir dir;
  SegmentationModel m =
      SegmentationModel::Train(ToySet(2), CamVid(), SmallOptions(), NullProgress());
  EXPECT_FALSE(m.crf().has_value());
  ModelCrf fit{.theta_p = 0, .theta_v = 2.5, .pn_theta_v = 1, .class_weighting = 1};
  fit.fitted_on = "a test";
  m.SetCrf(fit);
  const SegmentationModel loaded = SaveAndLoad(m, dir.path());
  ASSERT_TRUE(loaded.crf().has_value());
  EXPECT_EQ(json::Write(*loaded.crf()), json::Write(fit));
  EXPECT_EQ(loaded.crf()->pn_truncation, ImageCrfOptions{}.pn_truncation);

  ModelCrf bad = fit;
  bad.pn_truncation = 0.9;
  EXPECT_NE(ErrorOf([&] { m.SetCrf(bad); }).find("P^N truncation"), std::string::npos);
  ASSERT_EQ(m.crf()->pn_truncation, fit.pn_truncation);  // unchanged by the refused fit

  const std::string bytes = testing::ReadFile(dir / "m.semapseg");
  std::string wide = bytes;
  wide.replace(wide.find("\"pn_truncation\":0.1"), 19, "\"pn_truncation\":0.9");
  testing::WriteFile(dir / "wide.semapseg", WithRenewedChecksum(wide));
  std::string e = ErrorOf([&] { SegmentationModel::Load(dir / "wide.semapseg"); });
  EXPECT_NE(e.find("wide.semapseg: segmentation model header: image CRF options: P^N truncation"),
            std::string::npos)
      << e;
  std::string typed = bytes;
  typed.replace(typed.find("\"pn\":true"), 9, "\"pn\":1234");
  testing::WriteFile(dir / "typed.semapseg", WithRenewedChecksum(typed));
  e = ErrorOf([&] { SegmentationModel::Load(dir / "typed.semapseg"); });
  EXPECT_NE(e.find("typed.semapseg: segmentation model header: crf.pn: expected true or false"),
            std::string::npos)
      << e;

  m.SetCrf(std::nullopt);
  EXPECT_FALSE(SaveAndLoad(m, dir.path()).crf().has_value());
}

TEST(SegmentationModel, LabelSetMismatchIsAnError) {
  const SegmentationModel m =
      SegmentationModel::Train(ToySet(2), CamVid(), SmallOptions(), NullProgress());
  EXPECT_NO_THROW(m.CheckLabelSet(CamVid(), "x"));
  const std::string e = ErrorOf([&] { m.CheckLabelSet(LabelSet::Load("road13"), "data/set"); });
  EXPECT_NE(e.find("data/set: label set 'road13'"), std::string::npos) << e;
}

TEST(SegmentationModel, DepthModelNeedsDepth) {
  const TrainingSet set = ToySetWithDepth(3);
  const SegmentationModel m =
      SegmentationModel::Train(set, CamVid(), SmallOptions(), NullProgress());
  EXPECT_TRUE(m.uses_depth());
  EXPECT_NE(ErrorOf([&] { Classify(m, ToyScene(1).image); }).find("depth"), std::string::npos);
  // Depth on some images only.
  TrainingSet mixed{3, [&](int i) {
                      TrainingImage t = set.load(i);
                      if (i == 1) t.depth.reset();
                      return t;
                    }};
  EXPECT_NE(ErrorOf([&] {
              SegmentationModel::Train(mixed, CamVid(), SmallOptions(), NullProgress());
            }).find("2 of 3"),
            std::string::npos);
}

// A network small enough to train on the toy scenes in seconds.
SegmentationOptions SmallNetwork() {
  SegmentationOptions o;
  o.kind = UnaryKind::kNetwork;
  o.network.width = 8;
  o.network.scale = 1.0;
  o.network.steps = 150;
  o.network.batch = 4;
  o.network.crop_width = 64;
  o.network.crop_height = 48;
  o.network.learning_rate = 1e-2;
  o.network.photometric = 0;  // the toy scenes share one light; the jitter's test sets its own
  return o;
}

// The share of non-void pixels of toy scenes 900.. that `m` labels right, each image first passed
// through `light`.
double ToyAccuracy(const SegmentationModel& m, int images,
                   const std::function<cv::Mat(const cv::Mat&)>& light = {}) {
  int correct = 0, total = 0;
  for (int i = 0; i < images; ++i) {
    const TrainingImage t = ToyScene(900 + i);
    const cv::Mat pred = ArgmaxLabels(Classify(m, light ? light(t.image) : t.image));
    for (int y = 0; y < t.labels.rows; ++y) {
      for (int x = 0; x < t.labels.cols; ++x) {
        if (t.labels.at<uint8_t>(y, x) == 11) continue;
        correct += pred.at<uint8_t>(y, x) == t.labels.at<uint8_t>(y, x);
        ++total;
      }
    }
  }
  return static_cast<double>(correct) / total;
}

TEST(NetworkModel, LearnsToyScenes) {
  const SegmentationModel m =
      SegmentationModel::Train(ToySet(12), CamVid(), SmallNetwork(), NullProgress());
  EXPECT_EQ(m.kind(), UnaryKind::kNetwork);
  EXPECT_FALSE(m.uses_depth());
  const nlohmann::json& training = m.info()["training"];
  EXPECT_EQ(training["steps"], 150);
  EXPECT_EQ(training["stopped"], "steps");
  // The loss falls: measured 0.514 over the first 75 steps, 0.067 over the last 75.
  EXPECT_LT(training["last_loss"].get<double>(), 0.25 * training["first_loss"].get<double>());
  const ClassScores s = Classify(m, ToyScene(900).image);
  float sum = 0;
  for (float v : s.pixel(5, 5)) sum += v;
  EXPECT_NEAR(sum, 1.0F, 1e-4);
  const double accuracy = ToyAccuracy(m, 3);
  std::printf("loss %.3f -> %.3f, accuracy %.4f\n", training["first_loss"].get<double>(),
              training["last_loss"].get<double>(), accuracy);
  // Measured 98.8 % with the default test scales, 98.9 % with one pass (the forest 99.5 %), the
  // same with 1 and 2 threads; the misses are the car's boundary pixels.
  EXPECT_GT(accuracy, 0.97);

  // The test-time scales: their probabilities are the mean of one pass at each scale, and a
  // pass at another scale does see another image.
  const cv::Mat image = ToyScene(900).image;
  const ClassScores mean = Classify(m, image, nullptr, 2, {.scales = {0.75, 1.25}});
  const ClassScores a = Classify(m, image, nullptr, 2, {.scales = {0.75}});
  const ClassScores b = Classify(m, image, nullptr, 2, {.scales = {1.25}});
  float off = 0, apart = 0;
  for (std::size_t i = 0; i < mean.p.size(); ++i) {
    off = std::max(off, std::abs(mean.p[i] - 0.5F * (a.p[i] + b.p[i])));
    apart = std::max(apart, std::abs(a.p[i] - b.p[i]));
  }
  EXPECT_LT(off, 1e-6F);
  EXPECT_GT(apart, 0.01F);
  EXPECT_NE(ErrorOf([&] {
              Classify(m, image, nullptr, 2, {.scales = {3.0}});
            }).find("test scale 3 is outside [0.25, 2]"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              Classify(m, image, nullptr, 2, {.scales = {}});
            }).find("at least one test scale"),
            std::string::npos);
}

// Dusk: dark midtones (gamma 2.2) and washed-out colour (saturation 0.3).
cv::Mat Dusk(const cv::Mat& bgr) {
  cv::Mat lut(1, 256, CV_8UC1), dark, grey, grey3, dusk;
  for (int v = 0; v < 256; ++v) {
    lut.at<uint8_t>(v) = cv::saturate_cast<uint8_t>(255 * std::pow(v / 255.0, 2.2));
  }
  cv::LUT(bgr, lut, dark);
  cv::cvtColor(dark, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, grey3, cv::COLOR_GRAY2BGR);
  cv::addWeighted(dark, 0.3, grey3, 0.7, 0, dusk);
  return dusk;
}

TEST(NetworkModel, PhotometricJitterHoldsUpUnderOtherLight) {
  SegmentationOptions o = SmallNetwork();
  const SegmentationModel plain = SegmentationModel::Train(ToySet(12), CamVid(), o, NullProgress());
  o.network.photometric = 0.8;
  const SegmentationModel jittered =
      SegmentationModel::Train(ToySet(12), CamVid(), o, NullProgress());
  EXPECT_EQ(jittered.info()["options"]["network"]["photometric"], 0.8);
  const double plain_dusk = ToyAccuracy(plain, 3, Dusk);
  const double jittered_day = ToyAccuracy(jittered, 3);
  const double jittered_dusk = ToyAccuracy(jittered, 3, Dusk);
  std::printf("dusk: plain %.4f, jittered %.4f; daylight, jittered %.4f\n", plain_dusk,
              jittered_dusk, jittered_day);
  // Measured at dusk 95.9 % without the jitter and 98.9 % with it (98.7 % in daylight), with 1
  // and 2 threads. The margin is half the measured gain. Dusk's gamma 2.2 lies beyond the
  // trained ones (at most 2 at 0.8), so the jittered network must also extrapolate a little.
  EXPECT_GT(jittered_day, 0.97);
  EXPECT_GT(jittered_dusk, plain_dusk + 0.015);

  o.network.photometric = 1;
  EXPECT_NE(ErrorOf([&] { o.Check(); }).find("photometric must be in [0, 0.9]"), std::string::npos);
}

TEST(NetworkModel, SaveLoadRoundTripIsBitIdentical) {
  ScratchDir dir;
  SegmentationOptions o = SmallNetwork();
  o.network.steps = 5;
  SegmentationModel m = SegmentationModel::Train(ToySet(4), CamVid(), o, NullProgress());
  m.RecordCommand("semap train --kind fcn");
  const SegmentationModel loaded = SaveAndLoad(m, dir.path());
  ASSERT_NE(loaded.network(), nullptr);
  EXPECT_EQ(loaded.network()->width(), 8);
  EXPECT_EQ(loaded.info()["command"], "semap train --kind fcn");
  EXPECT_EQ(loaded.info()["options"]["kind"], "fcn");
  // The class frequencies reach the class-weighted Potts as the forest's do.
  EXPECT_EQ(loaded.BoundaryCosts(1.0).size(), 11U);
}

TEST(NetworkModel, BadNetworkFilesAreErrors) {
  ScratchDir dir;
  SegmentationOptions o = SmallNetwork();
  o.network.steps = 1;
  SegmentationModel::Train(ToySet(2), CamVid(), o, NullProgress()).Save(dir / "m.semapseg");
  const std::string bytes = testing::ReadFile(dir / "m.semapseg");
  for (const std::size_t keep : {std::size_t{200}, bytes.size() / 2, bytes.size() - 3}) {
    testing::WriteFile(dir / "cut.semapseg", bytes.substr(0, keep));
    const std::string e = ErrorOf([&] { SegmentationModel::Load(dir / "cut.semapseg"); });
    EXPECT_NE(e.find("cut.semapseg: segmentation model is truncated"), std::string::npos) << e;
  }
  // A header whose architecture does not fit the parameters (width 8 -> 9), checksum renewed.
  std::string wider = bytes;
  wider.replace(wider.find("\"network_width\":8"), 17, "\"network_width\":9");
  testing::WriteFile(dir / "wide.semapseg", WithRenewedChecksum(wider));
  const std::string e = ErrorOf([&] { SegmentationModel::Load(dir / "wide.semapseg"); });
  EXPECT_NE(e.find("wide.semapseg: network has"), std::string::npos) << e;
  // A parameter that is not a number.
  std::string nan = bytes;
  const float not_a_number = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan.data() + nan.size() - 8 - 4 * 10, &not_a_number, 4);
  testing::WriteFile(dir / "nan.semapseg", WithRenewedChecksum(nan));
  EXPECT_NE(ErrorOf([&] { SegmentationModel::Load(dir / "nan.semapseg"); }).find("not finite"),
            std::string::npos);
  // Without the renewed checksum the same change is corruption.
  testing::WriteFile(dir / "nan.semapseg", nan);
  EXPECT_NE(ErrorOf([&] { SegmentationModel::Load(dir / "nan.semapseg"); }).find("corrupt"),
            std::string::npos);
}

TEST(NetworkModel, TakesNoDepthAndChecksItsOptions) {
  EXPECT_NE(ErrorOf([&] {
              SegmentationModel::Train(ToySetWithDepth(2), CamVid(), SmallNetwork(),
                                       NullProgress());
            }).find("toy0: the network unary takes no depth cues"),
            std::string::npos);
  SegmentationOptions o = SmallNetwork();
  o.network.scale = 0;
  EXPECT_NE(ErrorOf([&] {
              SegmentationModel::Train(ToySet(2), CamVid(), o, NullProgress());
            }).find("scale must be in (0, 1]"),
            std::string::npos);
}

TEST(TrainingSet, BadLabelImagesAreErrors) {
  ScratchDir dir;
  const TrainingImage t = ToyScene(1);
  WriteImage(dir / "img" / "a.png", t.image);
  // Colour labels with an unknown colour.
  cv::Mat colors(t.image.size(), CV_8UC3, cv::Scalar(128, 128, 128));  // sky in BGR
  colors.at<cv::Vec3b>(3, 4) = {1, 2, 3};
  WriteImage(dir / "lab" / "a.png", colors);
  const TrainingSet set = TrainingSetFromFolders(dir / "img", dir / "lab", CamVid());
  const std::string e = ErrorOf([&] { set.load(0); });
  EXPECT_NE(e.find("lab/a.png"), std::string::npos) << e;
  // An index label image of another size.
  WriteImage(dir / "lab" / "a.png", cv::Mat(10, 10, CV_8UC1, cv::Scalar(3)));
  const std::string s = ErrorOf([&] { set.load(0); });
  EXPECT_NE(s.find("10x10 does not match the 96x64"), std::string::npos) << s;
  // An id outside the label set.
  WriteImage(dir / "lab" / "a.png", cv::Mat(t.image.size(), CV_8UC1, cv::Scalar(40)));
  EXPECT_NE(ErrorOf([&] { set.load(0); }).find("lab/a.png"), std::string::npos);
  // A missing label image.
  WriteImage(dir / "img" / "b.png", t.image);
  EXPECT_NE(ErrorOf([&] {
              TrainingSetFromFolders(dir / "img", dir / "lab", CamVid());
            }).find("has no label image"),
            std::string::npos);
  // Through training: the error surfaces from the worker threads as a semap::Error.
  std::filesystem::remove(dir / "img" / "b.png");
  EXPECT_NE(ErrorOf([&] {
              SegmentationModel::Train(set, CamVid(), SmallOptions(), NullProgress());
            }).find("lab/a.png"),
            std::string::npos);
}

}  // namespace
}  // namespace semap
