// A drive run as segments (`semap run --frames A:B --context C`) and merged (`semap run
// --merge`) against one run over the whole drive: the per-frame outputs and the ground map are
// the same bytes, the fused mesh the same within float rounding, and the segments' own frames
// must cover the drive exactly once.

#include "pipeline/segments.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <set>
#include <tuple>

#include "core/progress.h"
#include "core/resources.h"
#include "io/atomic_file.h"
#include "io/ply.h"
#include "pipeline/default_pipeline.h"
#include "pipeline/workflow.h"
#include "recursive/recursive_sequence.h"
#include "small_street.h"
#include "street_models.h"
#include "testing.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 30;
constexpr int kSplit = 14;   // segment A's own frames are 0:14, B's 14:30
constexpr int kContext = 4;  // the multi-view depth test's 4 neighbours on either side

// Every stage runs in the segments but the labelled mesh and export: those run whole in the
// merge, on the merged parts.
const std::vector<std::string> kSegmentStages = {"depth",     "labels",    "fusion",
                                                 "groundmap", "recursive", "octree"};

class SegmentsTest : public testing::SmallStreetTest<kFrames> {
 protected:
  static void SetUpTestSuite() {
    testing::SmallStreetTest<kFrames>::SetUpTestSuite();
    const Dataset street = Street();
    testing::TrainStreetModels(street, Dir(), 3);
    const Pipeline pipeline = MakeDefaultPipeline(Config());
    PipelineOptions segment;
    segment.only = kSegmentStages;
    pipeline.Run(street.Segment(0, kSplit + kContext, 0, kSplit), Dir() / "a", segment,
                 NullProgress());
    pipeline.Run(street.Segment(kSplit - kContext, kFrames, kSplit, kFrames), Dir() / "b", segment,
                 NullProgress());
    PipelineOptions merge;
    merge.merge_from = {Dir() / "b", Dir() / "a"};  // in any order
    for (const StageOutcome& s :
         pipeline.Run(street, Dir() / "merged", merge, NullProgress()).stages) {
      merged_[s.name] = s.summary;
    }
    for (const StageOutcome& s :
         pipeline.Run(street, Dir() / "single", {}, NullProgress()).stages) {
      single_[s.name] = s.summary;
    }
  }
  static void TearDownTestSuite() {
    merged_.clear();
    single_.clear();
    testing::SmallStreetTest<kFrames>::TearDownTestSuite();
  }

  // The drive's own poses (a workflow gives the drive's odometry through --poses instead).
  static PipelineConfig Config() {
    PipelineConfig config;
    config.given_poses = true;
    config.label_model = (Dir() / "street.semapseg").string();  // TrainStreetModels' files
    config.recursive_model = (Dir() / "street.semaprec").string();
    config.labelling.stride = 4;
    return config;
  }
  static bool SameBytes(const fs::path& relative) {
    return ReadFileBytes(Dir() / "merged" / relative) == ReadFileBytes(Dir() / "single" / relative);
  }

  static inline std::map<std::string, nlohmann::json> merged_, single_;
};

TEST_F(SegmentsTest, EachSegmentAccumulatesOnlyItsOwnFrames) {
  const Project a = Project::Open(Dir() / "a");
  const Project b = Project::Open(Dir() / "b");
  // Depth over the context too (the neighbours' maps test each map), the models over the own.
  EXPECT_EQ(a.FindStage("depth")->summary["frames"], kSplit + kContext);
  EXPECT_EQ(b.FindStage("depth")->summary["frames"], kFrames - kSplit + kContext);
  EXPECT_EQ(a.FindStage("fusion")->summary["frames"], kSplit);
  EXPECT_EQ(b.FindStage("fusion")->summary["frames"], kFrames - kSplit);
  EXPECT_EQ(a.FindStage("groundmap")->summary["frames"], kSplit);
  EXPECT_EQ(b.FindStage("labels")->summary["frames"], kFrames - kSplit);
  EXPECT_EQ(b.dataset()["segment"],
            (nlohmann::json{{"offset", kSplit - kContext}, {"core", {kSplit, kFrames}}}));
  EXPECT_EQ(a.FindStage("octree")->summary["frames"], kSplit);
  EXPECT_FALSE(a.Has("semantic3d"));  // not asked for, not mergeable: it runs in the merge
}

TEST_F(SegmentsTest, PerFrameOutputsAreTheSingleRunsBytes) {
  // The context gives each map of a segment's own frames all the neighbours the whole run
  // gives it, so the multi-view depth is identical, and so are the labels computed from it.
  for (int frame : {0, kSplit - 1, kSplit, kFrames - 1}) {
    SCOPED_TRACE(frame);
    EXPECT_TRUE(SameBytes("depth/" + FrameStem(frame) + ".pfm"));
    EXPECT_TRUE(SameBytes("depth/" + FrameStem(frame) + ".sigma.pfm"));
    EXPECT_TRUE(SameBytes("labels/index/" + FrameStem(frame) + ".png"));
    EXPECT_TRUE(SameBytes("labels/scores/" + FrameStem(frame) + ".npz"));
  }
  EXPECT_EQ(merged_["depth"]["frames"], kFrames);
  EXPECT_EQ(merged_["depth"]["bands"], single_["depth"]["bands"]);
  // The confusion matrices of the segments' own frames add up to the whole run's.
  for (const char* key : {"unary_global_pct", "global_pct", "class_average_pct", "mean_iou_pct"}) {
    EXPECT_EQ(merged_["labels"][key], single_["labels"][key]) << key;
  }
  EXPECT_EQ(merged_["labels"]["frames"], kFrames);
}

TEST_F(SegmentsTest, GroundMapCellsAreIdentical) {
  // Uniform weights are whole numbers: the segments' vote tiles add up exactly.
  EXPECT_TRUE(SameBytes("groundmap/map_labels.png"));
  EXPECT_TRUE(SameBytes("groundmap/confidence.png"));
  for (const char* key : {"observed_cells", "global_pct", "top_down_pct", "shadow_pct"}) {
    EXPECT_EQ(merged_["groundmap"][key], single_["groundmap"][key]) << key;
  }
}

// Faces keyed by their corners rounded to 0.1 mm, corners sorted: a seam meshed twice would
// give duplicates.
std::multiset<std::tuple<long, long, long, long, long, long, long, long, long>> FaceKeys(
    const TriangleMesh& mesh) {
  std::multiset<std::tuple<long, long, long, long, long, long, long, long, long>> keys;
  for (const Eigen::Vector3i& f : mesh.faces) {
    std::array<std::array<long, 3>, 3> c;
    for (int k = 0; k < 3; ++k) {
      for (int d = 0; d < 3; ++d) c[k][d] = std::lround(mesh.vertices[f[k]][d] * 1e4);
    }
    std::sort(c.begin(), c.end());
    keys.insert({c[0][0], c[0][1], c[0][2], c[1][0], c[1][1], c[1][2], c[2][0], c[2][1], c[2][2]});
  }
  return keys;
}

template <class Keys>
int Duplicates(const Keys& keys) {
  int duplicates = 0;
  for (auto it = keys.begin(); it != keys.end(); it = keys.upper_bound(*it)) {
    duplicates += keys.count(*it) > 1;
  }
  return duplicates;
}

TEST_F(SegmentsTest, TheMergedMeshMatchesWithoutDuplicatedOrMissingSurfaceAtTheSeam) {
  // Measured: the same accuracy, completeness and face count as the whole run; the TSDF
  // averages differ from the whole run's only in float rounding (the order of the sums).
  EXPECT_NEAR(merged_["fusion"]["accuracy_pct"].get<double>(),
              single_["fusion"]["accuracy_pct"].get<double>(), 0.5);
  EXPECT_NEAR(merged_["fusion"]["completeness_pct"].get<double>(),
              single_["fusion"]["completeness_pct"].get<double>(), 0.5);
  const TriangleMesh merged = ReadPlyMesh(Dir() / "merged/fusion/mesh.ply");
  const TriangleMesh single = ReadPlyMesh(Dir() / "single/fusion/mesh.ply");
  EXPECT_NEAR(static_cast<double>(merged.faces.size()), static_cast<double>(single.faces.size()),
              1e-3 * single.faces.size());
  const auto keys = FaceKeys(merged);
  const auto reference = FaceKeys(single);
  EXPECT_EQ(Duplicates(keys), Duplicates(reference));
  // Missing surface would show as faces of the whole run that the merge lacks.
  std::vector<std::tuple<long, long, long, long, long, long, long, long, long>> missing;
  std::set_difference(reference.begin(), reference.end(), keys.begin(), keys.end(),
                      std::back_inserter(missing));
  EXPECT_LT(missing.size(), 1e-3 * reference.size());
}

TEST_F(SegmentsTest, TheMergedOctreeMatchesTheSingleRuns) {
  // Log-odds and class counts add; they differ from the whole run's only where a leaf's sum
  // reaches a clamping bound (measured: the same figures to 0.1 points).
  for (const char* key :
       {"occupied_near_surface_pct", "free_off_surface_pct", "labels_after_crf_accuracy_pct"}) {
    EXPECT_NEAR(merged_["octree"][key].get<double>(), single_["octree"][key].get<double>(), 0.5)
        << key;
  }
  EXPECT_NEAR(merged_["octree"]["occupied_leaves"].get<double>(),
              single_["octree"]["occupied_leaves"].get<double>(),
              0.01 * single_["octree"]["occupied_leaves"].get<double>());
}

TEST_F(SegmentsTest, TheRecursiveLabellerIsScoredOnEveryFrameOnce) {
  // A segment's recursion starts at its context, not at the drive's start, so its first own
  // frames differ a little from the whole run's; every frame is scored exactly once.
  const RecursiveEvaluation merged = RecursiveEvaluation::Read(
      Dir() / "merged/recursive/evaluation.json", [](auto s) { return s; });
  const RecursiveEvaluation single = RecursiveEvaluation::Read(
      Dir() / "single/recursive/evaluation.json", [](auto s) { return s; });
  EXPECT_EQ(merged.truth_pixels, single.truth_pixels);
  ASSERT_TRUE(merged.recursive && single.recursive);
  EXPECT_EQ(merged.recursive->frames().size(), static_cast<size_t>(kFrames));
  EXPECT_NEAR(merged_["recursive"]["global_pct"].get<double>(),
              single_["recursive"]["global_pct"].get<double>(), 1.0);
}

TEST_F(SegmentsTest, TheMergeRunsTheOtherStagesOnTheMergedParts) {
  for (const char* stage : {"semantic3d", "export"}) {
    ASSERT_TRUE(merged_.count(stage)) << stage;
    EXPECT_FALSE(merged_[stage].contains("merged_segments")) << stage;
  }
  EXPECT_NEAR(merged_["export"]["agreement_pct"].get<double>(),
              single_["export"]["agreement_pct"].get<double>(), 0.5);
  EXPECT_NEAR(merged_["semantic3d"]["faces_vs_world_global_pct"].get<double>(),
              single_["semantic3d"]["faces_vs_world_global_pct"].get<double>(), 0.5);
  // A second merge finds every stage valid: the merged records carry a whole run's keys.
  const Project project = Project::Open(Dir() / "merged");
  PipelineOptions merge;
  merge.merge_from = {Dir() / "a", Dir() / "b"};
  for (const StagePlan& step : MakeDefaultPipeline(Config()).Plan(Street(), &project, merge)) {
    if (step.action != StagePlan::Action::kNotRun) {
      EXPECT_EQ(step.action, StagePlan::Action::kReuse) << step.name;
    }
  }
  // Its keys stand for the segments' records: a plain run over the project, or a merge of
  // segments run again, redoes the merged stages and those after them.
  for (const StagePlan& step : MakeDefaultPipeline(Config()).Plan(Street(), &project, {})) {
    if (step.name == "fusion" || step.name == "groundmap" || step.name == "export") {
      EXPECT_EQ(step.action, StagePlan::Action::kRun) << step.name;
    }
  }
}

TEST_F(SegmentsTest, SegmentsMustCoverTheDriveOnce) {
  const Dataset street = Street();
  EXPECT_NE(testing::ErrorOf([&] {
              OpenSegments({Dir() / "a"}, street);
            }).find("the segments end at frame 14 of 30"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] {
              OpenSegments({Dir() / "a", Dir() / "a", Dir() / "b"}, street);
            }).find("inside the segment before it"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] {
              OpenSegments({Dir() / "b"}, street);
            }).find("leaving a gap after frame -1"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] {
              OpenSegments({Dir() / "a", Dir() / "b"}, street.Segment(0, 20, 0, 20));
            }).find("a merge builds a whole drive"),
            std::string::npos);
}

TEST_F(SegmentsTest, AMergeRefusesSegmentsRunWithOtherOptions) {
  PipelineConfig other = Config();
  other.groundmap.map.gamma = 2;
  PipelineOptions merge;
  merge.merge_from = {Dir() / "a", Dir() / "b"};
  merge.only = {"groundmap"};
  const std::string error = testing::ErrorOf(
      [&] { MakeDefaultPipeline(other).Run(Street(), Dir() / "other", merge, NullProgress()); });
  EXPECT_NE(error.find("ran groundmap with other options than the merge's"), std::string::npos)
      << error;
}

TEST_F(SegmentsTest, AMergeRefusesSegmentsLabelledByAnotherVersionOfTheModel) {
  // The same model path, replaced (here: its time moved on) after the segments ran.
  const fs::path model = Dir() / "street.semapseg";
  const fs::file_time_type when = fs::last_write_time(model);
  fs::last_write_time(model, when + std::chrono::hours(1));
  PipelineOptions merge;
  merge.merge_from = {Dir() / "a", Dir() / "b"};
  merge.only = {"labels"};
  const std::string error = testing::ErrorOf(
      [&] { MakeDefaultPipeline(Config()).Run(Street(), Dir() / "newer", merge, NullProgress()); });
  fs::last_write_time(model, when);  // the other tests' merged project stays valid
  EXPECT_NE(error.find("ran labels on other inputs than the merge's"), std::string::npos) << error;
  EXPECT_NE(error.find("a/manifest.json"), std::string::npos) << error;
}

TEST(SplitIntoSegments, CoversTheDriveWithNoShortLastSegment) {
  using Ranges = std::vector<std::pair<int, int>>;
  EXPECT_EQ(SplitIntoSegments(1000, 500), (Ranges{{0, 500}, {500, 1000}}));
  EXPECT_EQ(SplitIntoSegments(1240, 500), (Ranges{{0, 500}, {500, 1240}}));
  EXPECT_EQ(SplitIntoSegments(1300, 500), (Ranges{{0, 500}, {500, 1000}, {1000, 1300}}));
  EXPECT_EQ(SplitIntoSegments(90, 500), (Ranges{{0, 90}}));
}

TEST_F(SegmentsTest, AWorkflowListsTheDrivesSegments) {
  WorkflowOptions options;
  options.segment_frames = kSplit;
  options.context = kContext;
  options.semap = "/usr/bin/semap";
  options.label_model = (Dir() / "street.semapseg").string();
  const fs::path dir = Dir() / "workflow";
  const std::vector<std::string> files = WriteWorkflow({Dir() / "street"}, options, dir);
  EXPECT_EQ(files.size(), 5U);
  const std::string config = ReadFileBytes(dir / "config.yaml");
  // 30 frames in segments of 14: the rest of 2 joins the second.
  EXPECT_NE(config.find("s000: [0, 14]\n      s001: [14, 30]\n"), std::string::npos) << config;
  EXPECT_NE(config.find("segment_stages: \"depth,fusion,octree,groundmap,labels\""),
            std::string::npos);
  // Quoted for the shell, in a YAML string: JSON's escapes keep a path's quotes and spaces.
  EXPECT_NE(config.find("--label-model '" + options.label_model + "'"), std::string::npos);
  EXPECT_NE(config.find("models: [\"" + options.label_model + "\"]\n"), std::string::npos);
  EXPECT_NE(config.find("\n  \"street\":\n"), std::string::npos) << "a drive's name is quoted";
  EXPECT_EQ(ReadFileBytes(dir / "Snakefile"), ReadFileBytes(ResourceDir() / "workflow/Snakefile"));
  options.segment_frames = 0;
  EXPECT_NE(testing::ErrorOf([&] {
              WriteWorkflow({Dir() / "street"}, options, dir);
            }).find("--segment-frames"),
            std::string::npos);
}

}  // namespace
}  // namespace semap
