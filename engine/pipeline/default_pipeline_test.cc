// The stages of `semap run` on the small synthetic street: what each writes, scored against the
// street's ground truth, what each records in the manifest, and which stages a changed option
// re-runs (only the changed stage and the stages that read its outputs).

#include "pipeline/default_pipeline.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <set>

#include "core/progress.h"
#include "io/dataset.h"
#include "io/frame_labels.h"
#include "io/kitti.h"
#include "io/pfm.h"
#include "recursive/recursive_sequence.h"
#include "segmentation/segmentation_model.h"
#include "segmentation/training_set.h"
#include "street_models.h"
#include "synth/sequence.h"
#include "testing.h"

namespace semap {
namespace {

namespace fs = std::filesystem;
using Action = StagePlan::Action;

// The street (8 frames at 620x188) and one run of the default pipeline over it, made once per
// process.
class DefaultPipelineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::ScratchDir;
    // Half the KITTI resolution: odometry finds too few corners in the 320x120 street of the
    // other sequence tests.
    SynthOptions street;
    street.frames = 8;
    street.Resize(620, 188);
    WriteSynthSequence(street, dir_->path() / "street", NullProgress());
    summary_ = new PipelineSummary(
        MakeDefaultPipeline(PipelineConfig{}).Run(Street(), ProjectDir(), {}, NullProgress()));
    std::printf("%s\n", summary_->BriefReport().c_str());
  }
  static void TearDownTestSuite() {
    delete summary_;
    delete dir_;
  }
  static Dataset Street() { return Dataset::Open(dir_->path() / "street"); }
  static fs::path ProjectDir() { return dir_->path() / "project"; }
  static const nlohmann::json& Summary(const std::string& stage) {
    for (const StageOutcome& outcome : summary_->stages) {
      if (outcome.name == stage) return outcome.summary;
    }
    ADD_FAILURE() << "no stage " << stage;
    static const nlohmann::json kNone;
    return kNone;
  }
  // The stages a run with `config` would run over the project (the others it reuses).
  static std::set<std::string> Reruns(const PipelineConfig& config) {
    const Project project = Project::Open(ProjectDir());
    std::set<std::string> run;
    for (const StagePlan& plan : MakeDefaultPipeline(config).Plan(Street(), &project, {})) {
      EXPECT_NE(plan.action, Action::kNotRun) << plan.name;
      if (plan.action == Action::kRun) run.insert(plan.name);
    }
    return run;
  }

  static testing::ScratchDir* dir_;
  static PipelineSummary* summary_;
};

testing::ScratchDir* DefaultPipelineTest::dir_ = nullptr;
PipelineSummary* DefaultPipelineTest::summary_ = nullptr;

// Without models there is no labels or recursive stage; the semantic stages take the street's
// ground-truth labels. Every figure below is deterministic (the same street, SGBM, seeded
// RANSAC; the parallel loops add in a fixed order), measured as noted.
TEST_F(DefaultPipelineTest, EveryStageWritesItsOutputsAndScoresThem) {
  std::vector<std::string> names;
  for (const StageOutcome& outcome : summary_->stages) {
    names.push_back(outcome.name);
    EXPECT_FALSE(outcome.reused) << outcome.name;
  }
  EXPECT_EQ(names, (std::vector<std::string>{"check", "odometry", "depth", "fusion", "octree",
                                             "semantic3d", "export", "groundmap"}));
  const Project project = Project::Open(ProjectDir());
  const ProjectLayout& layout = project.layout();
  for (const auto& [name, record] : project.stages()) {
    EXPECT_FALSE(record.key.empty()) << name;
    for (const std::string& output : record.outputs) {
      EXPECT_TRUE(fs::exists(ProjectDir() / output)) << name << ": " << output;
    }
  }

  EXPECT_EQ(Summary("check")["bad_frames"], 0);
  EXPECT_EQ(Summary("check")["frames"], 8);

  // Odometry: 8 poses, none lost, close to the truth (measured ATE 0.024 m over 6.0 m).
  const std::vector<Pose> poses = ReadKittiPoses(layout.OdometryPoses());
  ASSERT_EQ(poses.size(), 8U);
  EXPECT_EQ(Summary("odometry")["lost"], 0);
  EXPECT_NEAR(Summary("odometry")["ate_rmse_m"].get<double>(), 0.024, 0.002);

  // Depth: a map per frame, after the multi-view test (measured median error 1.40 %, binned at
  // 0.05 %, and 1 % of the depths dropped).
  for (int frame = 0; frame < 8; ++frame) {
    const cv::Mat depth = ReadPfm(layout.DepthMap(frame));
    EXPECT_EQ(depth.size(), cv::Size(620, 188)) << frame;
  }
  EXPECT_NEAR(Summary("depth")["median_rel_error_pct"].get<double>(), 1.40, 0.051);
  EXPECT_GT(Summary("depth")["consistency_dropped_pct"].get<double>(), 0.0);

  // Fusion, octree, labelled mesh, export and ground map, scored against the world. Measured
  // (the summaries round to 0.1): fusion 93.7 / 89.9 %, octree 68.7 % of the surface occupied
  // and 97.2 % of the space off it free, the labelled mesh 97.3 % of its faces right, the export
  // 99.21 % in agreement, the ground map 96.2 % right from above with vehicle IoU 0.794 (95.8 %
  // and 0.829 before the footprint offset and the 12 m overhang, which gain on the tuning and
  // the reported streets; this short street's few cars lose 0.04 of IoU). With OpenCV's
  // parabola sub-pixel reading (the default until 2026-12-25): 94.1 / 90.0 %, 68.9 / 97.3 %,
  // 99.23 %, 96.1 % and 0.791; on the 100-frame streets the equiangular reading moves the mesh
  // by at most 0.3 points (docs/results.md, "Sub-pixel disparity").
  EXPECT_NEAR(Summary("fusion")["accuracy_pct"].get<double>(), 93.7, 0.15);
  EXPECT_NEAR(Summary("fusion")["completeness_pct"].get<double>(), 89.9, 0.15);
  EXPECT_TRUE(fs::exists(layout.FusionMesh()));
  EXPECT_NEAR(Summary("octree")["occupied_near_surface_pct"].get<double>(), 68.7, 0.15);
  EXPECT_NEAR(Summary("octree")["free_off_surface_pct"].get<double>(), 97.2, 0.15);
  EXPECT_TRUE(fs::exists(layout.OctoMap()));
  EXPECT_EQ(Summary("semantic3d")["labels"], "ground truth");
  EXPECT_NEAR(Summary("semantic3d")["faces_vs_world_global_pct"].get<double>(), 97.3, 0.15);
  EXPECT_TRUE(fs::exists(layout.LabelledMesh()));
  EXPECT_NEAR(Summary("export")["agreement_pct"].get<double>(), 99.21, 0.05);
  EXPECT_NEAR(Summary("groundmap")["top_down_pct"].get<double>(), 96.2, 0.15);
  EXPECT_NEAR(Summary("groundmap")["vehicle_iou"].get<double>(), 0.794, 0.005);
  EXPECT_TRUE(fs::exists(layout.GroundMapJson()));
}

// The same config reuses every stage; a changed option re-runs its stage and every stage that
// reads that stage's outputs, and nothing else.
TEST_F(DefaultPipelineTest, AChangedOptionRerunsItsStageAndWhatReadsIt) {
  EXPECT_EQ(Reruns(PipelineConfig{}), std::set<std::string>{});

  PipelineConfig stereo;
  stereo.stereo.block_size = 7;
  EXPECT_EQ(Reruns(stereo), (std::set<std::string>{"depth", "fusion", "octree", "semantic3d",
                                                   "export", "groundmap"}));
  PipelineConfig odometry;
  odometry.odometry.window = 10;
  EXPECT_EQ(Reruns(odometry), (std::set<std::string>{"odometry", "depth", "fusion", "octree",
                                                     "semantic3d", "export", "groundmap"}));
  PipelineConfig fusion;
  fusion.fusion.tsdf.voxel_m = 0.08;
  EXPECT_EQ(Reruns(fusion), (std::set<std::string>{"fusion", "semantic3d", "export"}));
  PipelineConfig octree;
  octree.octree.max_depth_m = 15;
  EXPECT_EQ(Reruns(octree), std::set<std::string>{"octree"});
  PipelineConfig mesh;
  mesh.semantic3d.labelling.method = MeshLabelMethod::kVote;
  EXPECT_EQ(Reruns(mesh), (std::set<std::string>{"semantic3d", "export"}));
  PipelineConfig exported;
  exported.export_gt.max_depth_m = 25;
  EXPECT_EQ(Reruns(exported), std::set<std::string>{"export"});
  PipelineConfig map;
  map.groundmap.map.gamma = 2.5;
  EXPECT_EQ(Reruns(map), std::set<std::string>{"groundmap"});

  // Each stage records its own part of the config, so the record names the changed option.
  const Project project = Project::Open(ProjectDir());
  EXPECT_EQ(project.FindStage("fusion")->options["fusion"]["tsdf"]["voxel_m"],
            PipelineConfig{}.fusion.tsdf.voxel_m);
  EXPECT_FALSE(project.FindStage("groundmap")->options.contains("fusion"));
}

// With models, the labels stage labels every frame and the semantic stages take its labels
// instead of the ground truth; the recursive stage labels the sequence. Here both models are
// trained on the street itself (small forests; a test of the wiring, not of generalisation).
TEST_F(DefaultPipelineTest, TheModelStagesLabelTheFramesForTheSemanticStages) {
  const Dataset street = Street();
  const testing::StreetModels models = testing::TrainStreetModels(street, dir_->path(), 2);
  PipelineConfig config;
  config.label_model = models.segmentation.string();
  config.recursive_model = models.recursive.string();
  const fs::path project_dir = dir_->path() / "with_models";
  const PipelineSummary run =
      MakeDefaultPipeline(config).Run(street, project_dir, {}, NullProgress());
  std::printf("%s\n", run.BriefReport().c_str());
  std::map<std::string, nlohmann::json> summary;
  for (const StageOutcome& outcome : run.stages) summary[outcome.name] = outcome.summary;
  ASSERT_EQ(summary.size(), 10U);
  const ProjectLayout layout(project_dir);
  for (int frame = 0; frame < 8; ++frame) {
    EXPECT_TRUE(fs::exists(LabelIndexPath(layout.LabelsDir(), FrameStem(frame)))) << frame;
    EXPECT_TRUE(fs::exists(ClassScoresPath(layout.LabelsDir(), FrameStem(frame)))) << frame;
  }
  // Trained on these frames: high, but not exact. Measured: unary 96.4 %, CRF 97.5 %; the
  // recursive labeller 90.6 % (90.1 % frame by frame).
  EXPECT_GT(summary["labels"]["unary_global_pct"].get<double>(), 95.5);
  EXPECT_GT(summary["labels"]["global_pct"].get<double>(),
            summary["labels"]["unary_global_pct"].get<double>());
  for (const char* stage : {"semantic3d", "groundmap"}) {
    EXPECT_EQ(summary[stage]["labels"], layout.LabelsDir().string()) << stage;
  }
  EXPECT_GT(summary["recursive"]["global_pct"].get<double>(), 89.5);
  EXPECT_EQ(summary["recursive"]["frames"], 8);

  // A CRF option re-runs the labels stage and the stages that read its labels.
  const Project project = Project::Open(project_dir);
  PipelineConfig potts = config;
  potts.labelling.crf = LabelSequenceOptions::Crf::kPotts;
  std::set<std::string> reruns;
  for (const StagePlan& plan : MakeDefaultPipeline(potts).Plan(street, &project, {})) {
    if (plan.action == Action::kRun) reruns.insert(plan.name);
  }
  EXPECT_EQ(reruns,
            (std::set<std::string>{"labels", "octree", "semantic3d", "export", "groundmap"}));
}

}  // namespace
}  // namespace semap
