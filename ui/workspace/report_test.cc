// The report's content on a real project, without a display: each section present exactly when
// its stage is, its charts carrying the stages' own figures, the hand-label section, the frame
// marker of the viewer's dock, and a page whose every picture link resolves.
#include "ui/workspace/report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "edit/annotation_store.h"
#include "io/frame_labels.h"
#include "io/image_io.h"
#include "io/kitti.h"
#include "io/project.h"
#include "ui/workspace/small_project_fixture.h"

namespace semap::ui {
namespace {

namespace fs = std::filesystem;
using WorkspaceTest = SmallProjectTest;

const report::Chart* FindChart(const report::Section& s, const std::string& id) {
  for (const report::Chart& c : s.charts) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

TEST_F(WorkspaceTest, TheReportHasASectionPerStageWithTheStagesOwnFigures) {
  const SceneModel model = SceneModel::Open(project());
  semap::testing::ScratchDir out;
  const report::Report r = report::BuildReport(model, out.path(), {}, NullProgress());
  std::vector<std::string> ids;
  for (const report::Section& s : r.sections) ids.push_back(s.id);
  // No labels or recursive stage without models, no hand labels yet.
  EXPECT_EQ(ids, (std::vector<std::string>{"run", "odometry", "depth", "fusion", "octree",
                                           "semantic3d", "export", "groundmap"}));

  // The time chart is the manifest's record of each stage, in pipeline order.
  const Project p = Project::Open(project());
  const report::Chart* times = FindChart(*r.Find("run"), "stage_times");
  ASSERT_NE(times, nullptr);
  ASSERT_EQ(times->series.size(), 1U);
  ASSERT_EQ(times->categories.size(), p.stages().size());
  EXPECT_EQ(times->categories.front(), "check");
  for (size_t i = 0; i < times->categories.size(); ++i) {
    EXPECT_EQ(times->series[0].y[i], p.FindStage(times->categories[i])->seconds);
  }
  // The trajectory: the odometry's camera centres from above, beside the truth.
  const report::Chart* path = FindChart(*r.Find("odometry"), "trajectory");
  ASSERT_NE(path, nullptr);
  // Truth, odometry, and the frames the odometry lost (this small street loses some).
  const int lost = p.FindStage("odometry")->summary["lost"].get<int>();
  ASSERT_EQ(path->series.size(), lost > 0 ? 3U : 2U);
  if (lost > 0) {
    EXPECT_EQ(path->series[2].x.size(), static_cast<size_t>(lost));
  }
  const std::vector<Pose> estimate = ReadKittiPoses(p.layout().OdometryPoses());
  EXPECT_EQ(path->series[1].x.size(), estimate.size());
  EXPECT_EQ(path->series[1].y.back(), estimate.back().translation().z());
  EXPECT_TRUE(path->equal_axes);
  EXPECT_NE(FindChart(*r.Find("odometry"), "drift_translation"), nullptr);
  // The depth bands are the depth stage's summary.
  const report::Chart* bands = FindChart(*r.Find("depth"), "depth_bands");
  ASSERT_NE(bands, nullptr);
  const nlohmann::json& summary = p.FindStage("depth")->summary;
  ASSERT_EQ(bands->categories.size(), summary["bands"].size());
  EXPECT_EQ(bands->categories[0], "0-10 m");
  EXPECT_EQ(bands->series[0].y[1], summary["bands"][1]["median_rel_error_pct"].get<double>());
  // The histogram of relative depth error: shares of the pixels, adding up to at most 100 %.
  const report::Chart* histogram = FindChart(*r.Find("depth"), "depth_error_histogram");
  ASSERT_NE(histogram, nullptr);
  double total = 0;
  for (double share : histogram->series[0].y) total += share;
  EXPECT_GT(total, 50);
  EXPECT_LE(total, 100 + 1e-9);
  EXPECT_TRUE(fs::exists(out / "depth_frame.png"));
  // The ground map's pictures are copied beside the page.
  EXPECT_TRUE(fs::exists(out / "groundmap_map.png"));
  EXPECT_FALSE(r.Find("groundmap")->legend.empty());

  // Every picture the page links is the report's own: charts and shots are made by the
  // renderers (ui/report_command.cc), pictures are here already.
  report::WriteReportHtml(r, out.path());
  const std::string html = semap::testing::ReadFile(out / "index.html");
  const std::regex img(R"re(<img src="([^"]+)")re");
  std::vector<std::string> links;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), img); it != std::sregex_iterator();
       ++it) {
    links.push_back((*it)[1]);
  }
  EXPECT_EQ(links, report::ReportLinks(r));
  for (const report::Section& s : r.sections) {
    for (const report::Picture& picture : s.pictures) {
      EXPECT_TRUE(fs::exists(out / picture.file)) << picture.file;
    }
  }
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("http"), std::string::npos);  // nothing fetched from anywhere
}

TEST_F(WorkspaceTest, TheReportMarksTheViewersFrameAndCountsHandLabels) {
  const SceneModel model = SceneModel::Open(project());
  report::ReportOptions options;
  options.pictures = false;
  semap::testing::ScratchDir out;
  const report::Report r = report::BuildReport(model, out / "unused", options, NullProgress());
  EXPECT_FALSE(fs::exists(out / "unused"));  // nothing written
  EXPECT_EQ(FindChart(*r.Find("depth"), "depth_error_histogram"), nullptr);
  const report::Chart& path = *FindChart(*r.Find("odometry"), "trajectory");
  const report::Chart marked = report::MarkFrame(path, 3);
  ASSERT_EQ(marked.series.size(), path.series.size() + 1);
  EXPECT_EQ(marked.series.back().x, std::vector<double>{path.series[1].x[3]});
  EXPECT_EQ(marked.series.back().y, std::vector<double>{path.series[1].y[3]});
  EXPECT_EQ(report::MarkFrame(path, 99).series.size(), path.series.size());
  const report::Chart& times = *FindChart(*r.Find("run"), "stage_times");
  EXPECT_EQ(report::MarkFrame(times, 3).series.size(), times.series.size());

  // Two hand-labelled frames, one done: the section counts them and scores them against the
  // labels stage's prediction (here a copy of the first frame's labels, so 100 % and 0 %).
  const Project p = Project::Open(project());
  const AnnotationStore store(p.layout(), model.labels());
  const cv::Mat truth = model.LoadFrame(1).gt_labels;
  cv::Mat other = truth.clone();
  other.setTo(cv::Scalar(model.labels().void_id()));
  other(cv::Rect(0, 0, 10, 10)).setTo(cv::Scalar(4));
  store.Write(model.FrameStem(1), {truth, cv::Mat(truth.size(), CV_16UC1, cv::Scalar(0))});
  store.Write(model.FrameStem(2), {other, cv::Mat(truth.size(), CV_16UC1, cv::Scalar(0))});
  store.WriteStatus(
      {{model.FrameStem(1), FrameStatus::kDone}, {model.FrameStem(2), FrameStatus::kInProgress}});
  const fs::path predicted_dir = p.layout().LabelsDir();
  WriteImage(LabelIndexPath(predicted_dir, model.FrameStem(1)), truth);
  WriteImage(LabelIndexPath(predicted_dir, model.FrameStem(2)),
             cv::Mat(truth.size(), CV_8UC1, cv::Scalar(0)));
  const report::Report labelled =
      report::BuildReport(model, out / "unused", options, NullProgress());
  const report::Section* hand = labelled.Find("annotations");
  ASSERT_NE(hand, nullptr);
  EXPECT_EQ(hand->facts.at(0), (std::pair<std::string, std::string>{"frames done", "1 of 8"}));
  EXPECT_EQ(hand->facts.at(1).second, "1");
  const report::Chart& agreement = *FindChart(*hand, "annotation_agreement");
  EXPECT_EQ(agreement.categories, (std::vector<std::string>{"000001", "000002"}));
  EXPECT_EQ(agreement.series[0].y, (std::vector<double>{100.0, 0.0}));
  fs::remove_all(p.layout().AnnotationsDir());
  fs::remove_all(predicted_dir);
}

// A stage that skipped itself, or whose outputs are gone, keeps its section with the reason; the
// rest of the report is unharmed.
TEST_F(WorkspaceTest, TheReportSaysWhyASectionHasNothingToShow) {
  semap::testing::ScratchDir dir;
  const fs::path copy = dir / "project";
  fs::copy(project(), copy, fs::copy_options::recursive);
  nlohmann::json manifest = nlohmann::json::parse(semap::testing::ReadFile(copy / "manifest.json"));
  manifest["stages"]["groundmap"]["summary"] = {{"skipped", "no frame labels"}};
  semap::testing::WriteFile(copy / "manifest.json", manifest.dump());
  fs::remove(ProjectLayout(copy).OdometryPoses());
  report::ReportOptions options;
  options.pictures = false;
  const report::Report r =
      report::BuildReport(SceneModel::Open(copy), dir / "unused", options, NullProgress());
  const report::Section* map = r.Find("groundmap");
  ASSERT_NE(map, nullptr);
  EXPECT_EQ(map->note, "The stage skipped itself: no frame labels.");
  EXPECT_TRUE(map->shots.empty());
  EXPECT_EQ(map->title, "Ground map");
  const report::Section* odometry = r.Find("odometry");
  ASSERT_NE(odometry, nullptr);
  EXPECT_NE(odometry->note.find("poses.txt"), std::string::npos) << odometry->note;
  EXPECT_TRUE(odometry->charts.empty());
  EXPECT_FALSE(r.Find("depth")->charts.empty());
}

}  // namespace
}  // namespace semap::ui
