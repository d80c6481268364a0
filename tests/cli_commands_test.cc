// Every command that works on a dataset or a project, run as a user runs it on one small
// synthetic street (10 frames at 620x188, half the KITTI resolution, so that odometry finds
// enough corners), checking the figures and files it wrote against the street's ground truth.
//
// The figures below were measured on this street; the commands are deterministic (fixed seeds,
// OpenCV's SGBM, seeded RANSAC), so the bounds sit just outside the measured value, with the
// measurement beside each.

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "semap_cli.h"
#include "testing.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

using testing::CommandResult;
using testing::PrintedJson;
using testing::Semap;

nlohmann::json ReadJson(const fs::path& path) {
  return nlohmann::json::parse(testing::ReadFile(path));
}

// The number after `name` in a command's text report ("ATE RMSE   0.033 m").
double ReportedFigure(const CommandResult& r, const std::string& name) {
  std::smatch match;
  if (!std::regex_search(r.output, match, std::regex(name + R"(\s+([-0-9.]+))"))) {
    ADD_FAILURE() << "no '" << name << "' in\n" << r.output;
    return -1;
  }
  return std::stod(match[1]);
}

// The street and a `semap run` project of it, made once for the suite.
class CliCommandsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    shared_ = new testing::ScratchDir;
    const CommandResult synth =
        Semap("synth --frames 10 --width 620 --height 188 --out " + World());
    ASSERT_EQ(synth.exit_code, 0) << synth.output;
    const CommandResult run = Semap("run " + World() + " --out " + Project());
    ASSERT_EQ(run.exit_code, 0) << run.output;
    ready_ = true;
  }
  static void TearDownTestSuite() {
    delete shared_;
    shared_ = nullptr;
  }
  void SetUp() override { ASSERT_TRUE(ready_) << "the street or its project could not be made"; }

  static std::string World() { return (*shared_ / "world").string(); }
  static std::string Project() { return (*shared_ / "project").string(); }
  static fs::path Frames(const std::string& folder) {
    return fs::path(World()) / "sequences/00" / folder;
  }
  std::string Out(const std::string& name) const { return (scratch_ / name).string(); }

  // Runs a command that must succeed.
  static CommandResult Ok(const std::string& arguments) {
    CommandResult r = Semap(arguments);
    EXPECT_EQ(r.exit_code, 0) << "semap " << arguments << "\n" << r.output;
    return r;
  }

 private:
  static inline testing::ScratchDir* shared_ = nullptr;
  static inline bool ready_ = false;
  testing::ScratchDir scratch_;
};

// odometry writes one pose per frame, starting at the identity; eval-odometry scores it, and
// scores the ground truth against itself as exactly zero.
TEST_F(CliCommandsTest, OdometryFollowsTheStreetAndEvalOdometryScoresIt) {
  const std::string poses = Out("poses.txt");
  Ok("odometry " + World() + " --out " + poses + " --json " + Out("odometry.json"));
  const nlohmann::json summary = ReadJson(Out("odometry.json"));
  EXPECT_EQ(summary["frames"], 10);
  EXPECT_EQ(summary["lost"], 0);
  std::ifstream in(poses);
  std::vector<double> first(12);
  for (double& v : first) in >> v;
  EXPECT_EQ(first, (std::vector<double>{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}));
  int lines = 1;
  for (std::string line; std::getline(in, line);) lines += line.empty() ? 0 : 1;
  EXPECT_EQ(lines, 10);

  const std::string truth = (fs::path(World()) / "poses/00.txt").string();
  const CommandResult scored = Ok("eval-odometry --gt " + truth + " --est " + poses);
  // Measured: translation error 1.465 %, rotation 0.0352 deg/m, ATE 0.033 m over 7.2 m.
  EXPECT_NEAR(ReportedFigure(scored, "translation error"), 1.465, 0.05);
  EXPECT_NEAR(ReportedFigure(scored, "ATE RMSE"), 0.033, 0.005);
  EXPECT_NEAR(ReportedFigure(scored, "path length"), 7.2, 1e-9);
  const CommandResult exact = Ok("eval-odometry --gt " + truth + " --est " + truth);
  EXPECT_EQ(ReportedFigure(exact, "translation error"), 0.0);
  EXPECT_EQ(ReportedFigure(exact, "ATE RMSE"), 0.0);
}

// eval-depth scores SGBM by distance band against the ground-truth depth, and the multi-view
// test lowers the error.
TEST_F(CliCommandsTest, EvalDepthScoresBandsAndTheMultiViewTestHelps) {
  Ok("eval-depth " + World() + " --frames 0:6 --json " + Out("plain.json"));
  Ok("eval-depth " + World() + " --frames 0:6 --multiview 2 --json " + Out("multiview.json"));
  const nlohmann::json plain = ReadJson(Out("plain.json")), multi = ReadJson(Out("multiview.json"));
  EXPECT_EQ(plain["frames"], 6);
  // Medians are binned at 0.05 %. Measured: 2.25 % plain, 1.80 % with K = 2, which drops 1.54 %
  // of the depths; the 0-10 m band's 90th percentile falls from 7.05 to 5.35 %. (With OpenCV's
  // parabola sub-pixel reading, --subpixel parabola: 2.40 and 1.90 %.)
  EXPECT_NEAR(plain["metrics"]["median_rel_error_pct"], 2.25, 0.051);
  EXPECT_NEAR(multi["metrics"]["median_rel_error_pct"], 1.80, 0.051);
  EXPECT_NEAR(multi["consistency_dropped_pct"], 1.54, 0.1);
  EXPECT_EQ(plain["consistency_dropped_pct"], 0.0);
  EXPECT_LT(multi["metrics"]["bands"][0]["p90_rel_error_pct"].get<double>(),
            plain["metrics"]["bands"][0]["p90_rel_error_pct"].get<double>() - 1.0);
  const nlohmann::json& bands = plain["metrics"]["bands"];
  ASSERT_EQ(bands.size(), 4U);
  EXPECT_EQ(bands[0]["min_m"], 0.0);
  EXPECT_EQ(bands[3]["max_m"], 80.0);
}

// train makes a forest, label scores held-out frames with and without the CRF, crf applied to
// label's saved scores gives label's own CRF output byte for byte, and eval-labels agrees with
// label's evaluation.
TEST_F(CliCommandsTest, TrainLabelCrfAndEvalLabelsAgree) {
  const std::string model = Out("model.bin");
  Ok("train --dataset " + World() + " --frames 0:8 --trees 4 --max-depth 10 --out " + model);
  Ok("label " + World() + " --model " + model + " --frames 8:10 --crf pn --out " + Out("pn"));
  const nlohmann::json evaluation = ReadJson(Out("pn/evaluation.json"));
  const double unary = evaluation["unary"]["summary"]["global_accuracy"];
  const double crf = evaluation["crf"]["summary"]["global_accuracy"];
  // Measured on frames 8-9: unary 94.95 %, CRF 96.21 %.
  EXPECT_NEAR(unary, 0.9495, 0.003);
  EXPECT_NEAR(crf, 0.9621, 0.003);
  EXPECT_GT(crf, unary + 0.008);

  Ok("label " + World() + " --model " + model + " --frames 8:10 --crf none --float-scores --out " +
     Out("unary"));
  fs::create_directories(Out("images"));
  for (const char* stem : {"000008.png", "000009.png"}) {
    fs::copy_file(Frames("image_2") / stem, fs::path(Out("images")) / stem);
  }
  const CommandResult alone =
      Ok("crf " + Out("images") + " --scores " + Out("unary/scores") +
         " --labelset road13 --crf pn --model " + model + " --out " + Out("crf"));
  for (const char* stem : {"000008.png", "000009.png"}) {
    EXPECT_EQ(testing::ReadFile(fs::path(Out("crf/index")) / stem),
              testing::ReadFile(fs::path(Out("pn/index")) / stem))
        << stem;
  }
  const nlohmann::json energies = ReadJson(Out("crf/crf.json"));
  ASSERT_EQ(energies["frames"].size(), 2U);
  for (const auto& frame : energies["frames"]) {
    EXPECT_LT(frame["energy"].get<double>(), frame["energy_unary_argmin"].get<double>());
  }

  Ok("eval-labels --gt " + Frames("gt_labels").string() + " --pred " + Out("crf/index") +
     " --labelset road13 --allow-missing --out " + Out("scores.json"));
  const nlohmann::json scored = ReadJson(Out("scores.json"));
  EXPECT_DOUBLE_EQ(scored["summary"]["global_accuracy"].get<double>(), crf);
  EXPECT_EQ(scored["summary"]["frames"], 2);
}

// set-crf saves CRF parameters in the model; crf --model, label and run's labels stage then take
// them for every option the command line does not give, and a given option still wins.
TEST_F(CliCommandsTest, CrfParametersSavedInTheModelBecomeItsDefaults) {
  const std::string model = Out("model.bin"), fitted = Out("fitted.bin");
  Ok("train --dataset " + World() + " --frames 0:8 --trees 4 --max-depth 10 --out " + model);
  Ok("label " + World() + " --model " + model + " --frames 8:10 --float-scores --out " +
     Out("unary"));
  fs::create_directories(Out("images"));
  const std::vector<std::string> stems = {"000008.png", "000009.png"};
  for (const std::string& stem : stems) {
    fs::copy_file(Frames("image_2") / stem, fs::path(Out("images")) / stem);
  }
  const std::string crf = "crf " + Out("images") + " --scores " + Out("unary/scores") +
                          " --labelset road13 --crf pn --model ";
  const std::string chosen = " --theta-p 0 --theta-v 12 --pn-truncation 0.2 --class-weighting 0";
  Ok(crf + model + " --out " + Out("built_in"));
  Ok(crf + model + chosen + " --out " + Out("explicit"));
  const nlohmann::json saved =
      PrintedJson(Ok("set-crf " + model + chosen + " --fitted-on 'a test' --out " + fitted));
  EXPECT_EQ(saved["theta_v"], 12.0);
  EXPECT_EQ(saved["pn_theta_v"], 0.5);  // not given: the built-in value
  EXPECT_EQ(saved["fitted_on"], "a test");
  const CommandResult from_model = Ok(crf + fitted + " --out " + Out("from_model"));
  EXPECT_NE(from_model.output.find("CRF parameters fitted for the model"), std::string::npos);
  Ok(crf + fitted + " --theta-p 0.5 --theta-v 4 --pn-truncation 0.1 --class-weighting 1.5 --out " +
     Out("overridden"));
  Ok("label " + World() + " --model " + fitted + " --frames 8:10 --crf pn --out " + Out("label"));
  Ok("run " + World() + " --out " + Out("project") + " --only labels --label-model " + fitted);
  const auto index = [&](const std::string& dir, const std::string& stem) {
    return testing::ReadFile(fs::path(Out(dir)) / "index" / stem);
  };
  int changed = 0;
  for (const std::string& stem : stems) {
    changed += index("explicit", stem) != index("built_in", stem);
    EXPECT_EQ(index("from_model", stem), index("explicit", stem)) << stem;
    EXPECT_EQ(index("overridden", stem), index("built_in", stem)) << stem;
    EXPECT_EQ(index("label", stem), index("explicit", stem)) << stem;
    EXPECT_EQ(index("project/labels", stem), index("explicit", stem)) << stem;
  }
  EXPECT_EQ(changed, 2);  // the chosen parameters change both images' labels
  const nlohmann::json manifest = ReadJson(Out("project/manifest.json"));
  EXPECT_EQ(manifest["stages"]["labels"]["options"]["labelling"]["image_crf"]["theta_v"], 12.0);

  // A potts CRF does not take parameters fitted with P^N; a bad value is refused.
  const CommandResult potts =
      Ok("crf " + Out("images") + " --scores " + Out("unary/scores") +
         " --labelset road13 --crf potts --model " + fitted + " --out " + Out("potts"));
  EXPECT_NE(potts.output.find("fitted for Potts + P^N"), std::string::npos) << potts.output;
  const CommandResult bad = Semap("set-crf " + fitted + " --pn-truncation 0.9");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("P^N truncation must be in (0, 0.5]"), std::string::npos);
  EXPECT_EQ(PrintedJson(Ok("set-crf " + fitted + " --theta-v 6"))["theta_p"], 0.0);  // kept
}

// train-recursive learns from the first 8 frames, recursive labels all 10 with both scores.
TEST_F(CliCommandsTest, RecursiveLabellerTrainsAndLabelsTheSequence) {
  const std::string model = Out("recursive.bin");
  Ok("train-recursive " + World() + " --model " + model + " --frames 0:8 --no-tune");
  Ok("recursive " + World() + " --model " + model + " --out " + Out("recursive"));
  const nlohmann::json summary = ReadJson(Out("recursive/summary.json"));
  EXPECT_EQ(summary["frames"], 10);
  EXPECT_EQ(summary["fallbacks"], 0);
  // Measured: recursive 89.7 % global, 89.3 % class average; single frame 89.8 / 89.4 %.
  const nlohmann::json& evaluation = summary["evaluation"];
  EXPECT_NEAR(evaluation["recursive"]["global_pct"], 89.7, 0.3);
  EXPECT_NEAR(evaluation["recursive"]["average_pct"], 89.3, 0.3);
  EXPECT_NEAR(evaluation["single"]["global_pct"], 89.8, 0.3);
  for (int frame = 0; frame < 10; ++frame) {
    const std::string stem = cv::format("%06d", frame);
    const cv::Mat labels =
        cv::imread(Out("recursive/index/" + stem + ".png"), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(labels.size(), cv::Size(620, 188)) << stem;
    EXPECT_TRUE(fs::exists(Out("recursive/scores/" + stem + ".npz"))) << stem;
  }
}

// label-mesh labels the fused mesh from the frames' ground truth: the face vote leaves faces no
// frame sees, the mesh CRF labels them from their neighbours.
TEST_F(CliCommandsTest, LabelMeshVoteLeavesUnseenFacesAndTheCrfFillsThem) {
  const nlohmann::json vote = PrintedJson(Ok("label-mesh " + Project() + " --method vote"));
  const nlohmann::json crf = PrintedJson(Ok("label-mesh " + Project() + " --method crf"));
  EXPECT_EQ(vote["faces"], crf["faces"]);
  EXPECT_GT(vote["faces"].get<int>(), 100000);  // measured 143,198
  // Measured: vote 56,433 unseen faces, 98.7 % of the reprojected pixels right, 59.1 % of the
  // faces against the world (the unseen ones count as wrong); CRF 534 unseen, 98.3 % and 97.3 %.
  EXPECT_GT(vote["unseen_faces"].get<int>(), 50000);
  EXPECT_LT(crf["unseen_faces"].get<int>(), 1000);
  EXPECT_NEAR(vote["evaluation"]["reprojected_mesh"]["global_pct"], 98.7, 0.3);
  EXPECT_NEAR(crf["evaluation"]["reprojected_mesh"]["global_pct"], 98.3, 0.3);
  EXPECT_NEAR(vote["evaluation"]["faces_vs_world"]["global_pct"], 59.1, 0.5);
  EXPECT_NEAR(crf["evaluation"]["faces_vs_world"]["global_pct"], 97.3, 0.3);
  EXPECT_TRUE(fs::exists(fs::path(Project()) / "semantic3d/labelled_mesh.ply"));
}

// export-gt renders the synthetic world's own mesh into every frame: that is the dataset's
// ground truth, up to the pixels on label edges.
TEST_F(CliCommandsTest, ExportGtOfTheWorldMeshIsTheDatasetsGroundTruth) {
  Ok("export-gt " + Project() + " --mesh world --poses dataset --out " + Out("export"));
  const nlohmann::json exported = ReadJson(Out("export/export.json"));
  EXPECT_EQ(exported["frames"], 10);
  // Measured: 99.979 % of 644,911 pixels agree; instance IoU mean 0.9988, lowest 0.970.
  const nlohmann::json& evaluation = exported["evaluation"];
  EXPECT_GT(evaluation["label_agreement"].get<double>(), 0.9995);
  EXPECT_GT(evaluation["instance_mean_iou"].get<double>(), 0.998);
  EXPECT_GT(evaluation["instance_min_iou"].get<double>(), 0.96);
  const cv::Mat exported3 = cv::imread(Out("export/labels/000003.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat truth3 =
      cv::imread((Frames("gt_labels") / "000003.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(exported3.size(), truth3.size());
  const cv::Mat drawn = exported3 != 255;
  const int agree = cv::countNonZero(drawn & (exported3 == truth3));
  EXPECT_GT(agree, 0.999 * cv::countNonZero(drawn));
  EXPECT_GT(cv::countNonZero(drawn), 0.4 * drawn.total());
}

// propagate lifts frame 4's ground truth onto the fused mesh and renders it into frames 1-7:
// the labelled frame is covered best and agrees best, and agreement falls with distance.
TEST_F(CliCommandsTest, PropagateCarriesOneFramesLabelsToItsNeighbours) {
  Ok("propagate " + Project() + " --frame 4 --labels gt --radius 3 --out " + Out("pre"));
  const nlohmann::json exported = ReadJson(Out("pre/export.json"));
  const nlohmann::json& frames = exported["per_frame"];
  ASSERT_EQ(frames.size(), 7U);
  std::map<int, nlohmann::json> by_frame;
  for (const auto& f : frames) by_frame[f["frame"].get<int>()] = f;
  ASSERT_EQ(by_frame.begin()->first, 1);
  ASSERT_EQ(by_frame.rbegin()->first, 7);
  // Measured agreement: 0.9959 at frame 4; 0.984 / 0.960 / 0.946 at frames 5 / 6 / 7; coverage
  // 0.41 at frame 4 and at most 0.27 elsewhere.
  EXPECT_GT(by_frame[4]["agreement"].get<double>(), 0.994);
  for (const auto& [frame, f] : by_frame) {
    EXPECT_GT(f["agreement"].get<double>(), 0.94) << frame;
    if (frame != 4) {
      EXPECT_LT(f["coverage"].get<double>(), by_frame[4]["coverage"].get<double>()) << frame;
    }
  }
  EXPECT_GT(by_frame[5]["agreement"].get<double>(), by_frame[7]["agreement"].get<double>());
  EXPECT_TRUE(fs::exists(Out("pre/labels/000001.png")));
  EXPECT_FALSE(fs::exists(Out("pre/labels/000008.png")));
}

// view opens the project and saves its window: the labelled mesh is drawn in the 3D view, and
// --frame chooses the image shown.
TEST_F(CliCommandsTest, ViewScreenshotDrawsTheProjectAtTheFrameAsked) {
  if (std::getenv("DISPLAY") == nullptr) GTEST_SKIP() << "no X server (run under xvfb-run -a)";
  Ok("view " + Project() + " --frame 3 --screenshot " + Out("three.png"));
  Ok("view " + Project() + " --frame 8 --screenshot " + Out("eight.png"));
  const cv::Mat three = cv::imread(Out("three.png")), eight = cv::imread(Out("eight.png"));
  ASSERT_FALSE(three.empty());
  ASSERT_EQ(three.size(), eight.size());
  // Road (128, 64, 128) on the grey backdrop of the 3D view, in the window's top third, right of
  // the legend. Measured: 15,502 such pixels at 1600x950.
  const cv::Rect view3d(three.cols / 5, three.rows / 20, three.cols * 4 / 5, three.rows * 3 / 10);
  cv::Mat channels[3];
  cv::split(three(view3d), channels);
  const cv::Mat green = channels[1] + 40;
  const int purple = cv::countNonZero((channels[2] > green) & (channels[0] > green));
  EXPECT_GT(purple, 10000);
  // The image panel (the lower half) shows another frame. Measured: 25.5 % of its channel values
  // differ by more than 30 grey levels between frames 3 and 8.
  const cv::Rect panel(three.cols / 5, three.rows / 2, three.cols * 4 / 5, three.rows * 3 / 10);
  cv::Mat difference;
  cv::absdiff(three(panel), eight(panel), difference);
  EXPECT_GT(cv::countNonZero(difference.reshape(1) > 30), 0.15 * 3 * panel.area());
}

}  // namespace
}  // namespace semap
