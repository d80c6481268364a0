#include "pipeline/pipeline_config.h"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "pipeline/default_pipeline.h"
#include "testing.h"

namespace semap {
namespace {

PipelineConfig NonDefaultConfig() {
  PipelineConfig c;
  c.stereo.num_disparities = 64;
  c.stereo.mode = StereoOptions::Mode::kHh;
  c.odometry.window = 7;
  c.fusion.tsdf.voxel_m = 0.05;
  c.fusion.tsdf.weighting = TsdfOptions::Weighting::kInverseSquare;
  c.octree.max_depth_m = 12;
  c.octree.crf.clique_depths = {14, 15};
  c.given_poses = true;
  c.label_model = "/models/street.semapseg";
  c.labelling.crf = LabelSequenceOptions::Crf::kPotts;
  c.labelling.network.scales = {1.0, 1.5};
  c.labelling.image_crf.expansion.candidate_margin = std::numeric_limits<float>::infinity();
  c.semantic3d.labelling.method = MeshLabelMethod::kVote;
  c.mesh_labels = "gt";
  c.export_gt.max_depth_m = 40;
  c.groundmap.map.gamma = 2.5;
  c.groundmap.height = GroundMapSequenceOptions::Height::kStereo;
  c.recursive_model = "/models/street.semaprec";
  c.recursive.superpixels.region_size_px = 16;
  c.depth_consistency.min_agree = 2;
  return c;
}

TEST(PipelineConfigTest, RoundTripsThroughJson) {
  const PipelineConfig config = NonDefaultConfig();
  const nlohmann::json j = config.ToJson();
  EXPECT_EQ(j["stereo"]["mode"], "hh");
  EXPECT_EQ(j["labelling"]["image_crf"]["expansion"]["candidate_margin"], "inf");
  EXPECT_EQ(PipelineConfig::FromJson(j, "test").ToJson(), j);
  EXPECT_EQ(PipelineConfig::FromJson(nlohmann::json::object(), "test").ToJson(),
            PipelineConfig{}.ToJson());
  EXPECT_NE(testing::ErrorOf([&] {
              PipelineConfig::FromJson({{"fusion", {{"voxle_m", 0.1}}}}, "config.json");
            }).find("config.json.fusion.voxle_m: unknown key"),
            std::string::npos);
}

// What the stages of the default pipeline record is enough to rebuild the config they were made
// from: the viewer re-runs a project with exactly its own options.
TEST(PipelineConfigTest, TheStagesRecordsRebuildTheConfig) {
  testing::ScratchDir dir;
  const PipelineConfig config = NonDefaultConfig();
  Project project = Project::OpenOrCreate(dir / "project");
  const Pipeline pipeline = MakeDefaultPipeline(config);
  ASSERT_EQ(pipeline.stages().size(), 10u);  // the labels and recursive stages included
  for (const auto& stage : pipeline.stages()) {
    StageRecord record;
    record.options = stage->options();
    project.RecordStage(stage->name(), record);
  }
  EXPECT_EQ(PipelineConfig::FromProject(project).ToJson(), config.ToJson());
}

TEST(PipelineConfigTest, StagesThatRanWithDifferentOptionsAreNamed) {
  testing::ScratchDir dir;
  Project project = Project::OpenOrCreate(dir / "project");
  StageRecord fusion, octree;
  fusion.options = {{"given_poses", false}};
  octree.options = {{"given_poses", true}};
  project.RecordStage("fusion", fusion);
  project.RecordStage("octree", octree);
  const std::string error = testing::ErrorOf([&] { PipelineConfig::FromProject(project); });
  EXPECT_NE(error.find("stages fusion and octree ran with different \"given_poses\""),
            std::string::npos)
      << error;
  // A record of an older Semap (flat stereo options) is refused by name, not misread.
  StageRecord depth;
  depth.options = {{"num_disparities", 128}};
  Project old = Project::OpenOrCreate(dir / "old");
  old.RecordStage("depth", depth);
  EXPECT_NE(testing::ErrorOf([&] { PipelineConfig::FromProject(old); }).find("num_disparities"),
            std::string::npos);
}

TEST(PipelineConfigTest, OptionsAddedSinceARecordReadAsTheyRanThen) {
  // Records of before 2026-12-25: no sub-pixel reading (OpenCV's parabola) and no test-time
  // scales (one pass); today's defaults are the equiangular reading and three scales.
  testing::ScratchDir dir;
  Project project = Project::OpenOrCreate(dir / "project");
  const PipelineConfig today;
  nlohmann::json stereo = today.ToJson()["stereo"], labelling = today.ToJson()["labelling"];
  stereo.erase("subpixel");
  labelling.erase("network");
  StageRecord depth, labels;
  depth.options = {{"stereo", stereo}};
  labels.options = {{"labelling", labelling}};
  project.RecordStage("depth", depth);
  project.RecordStage("labels", labels);
  const PipelineConfig then = PipelineConfig::FromProject(project);
  EXPECT_EQ(then.stereo.subpixel, StereoOptions::Subpixel::kParabola);
  EXPECT_EQ(then.labelling.network.scales, std::vector<double>{1.0});
  EXPECT_EQ(today.stereo.subpixel, StereoOptions::Subpixel::kEquiangular);
  EXPECT_EQ(today.labelling.network.scales.size(), 3u);
}

TEST(PipelineConfigTest, TheDepthStageReadsTheOdometryPosesForItsMultiViewTest) {
  auto names = [](const Pipeline& p) {
    std::vector<std::string> out;
    for (const auto& stage : p.stages()) out.push_back(stage->name());
    return out;
  };
  const Pipeline by_default = MakeDefaultPipeline(PipelineConfig{});
  const std::vector<std::string> order = names(by_default);
  ASSERT_GE(order.size(), 3u);
  EXPECT_EQ(order[1], stage_names::kOdometry);
  EXPECT_EQ(order[2], stage_names::kDepth);
  EXPECT_EQ(
      by_default.Selected({stage_names::kDepth}),
      (std::set<std::string>{stage_names::kCheck, stage_names::kOdometry, stage_names::kDepth}));
  // Without the test the depth stage needs no poses.
  PipelineConfig single;
  single.depth_consistency.neighbours = 0;
  EXPECT_EQ(MakeDefaultPipeline(single).Selected({stage_names::kDepth}),
            (std::set<std::string>{stage_names::kCheck, stage_names::kDepth}));
}

}  // namespace
}  // namespace semap
