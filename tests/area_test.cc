// Two drives of one map area (docs/scale.md, "Areas"): a street and the drive back along it in
// the opposite lane (`semap synth --reverse`), their poses in one world frame. An area file makes
// them one dataset; each drive's project merged into the area (`semap run AREA --merge`) gives
// what one run over the area gives, and the per-frame stages keep to each drive.

#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "core/error.h"
#include "core/progress.h"
#include "io/atomic_file.h"
#include "io/ply.h"
#include "odometry/odometry_sequence.h"
#include "pipeline/default_pipeline.h"
#include "pipeline/segments.h"
#include "pipeline/workflow.h"
#include "small_street.h"
#include "testing.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 20;  // per drive

class AreaTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::ScratchDir;
    SynthOptions back = testing::SmallStreetOptions(kFrames);
    WriteSynthSequence(back, Dir() / "fwd", NullProgress());
    WriteSynthSequence(back, Dir() / "fwd2", NullProgress());  // the street driven again
    back.reverse = true;
    WriteSynthSequence(back, Dir() / "back", NullProgress());
    WriteArea(Dir() / "area.json", {"fwd", "back"});
    const Pipeline pipeline = MakeDefaultPipeline(Config());
    pipeline.Run(Dataset::Open(Dir() / "fwd"), Dir() / "p_fwd", {}, NullProgress());
    pipeline.Run(Dataset::Open(Dir() / "back"), Dir() / "p_back", {}, NullProgress());
    PipelineOptions merge;
    merge.merge_from = {Dir() / "p_back", Dir() / "p_fwd"};  // in any order
    for (const StageOutcome& s :
         pipeline.Run(Area(), Dir() / "merged", merge, NullProgress()).stages) {
      merged_[s.name] = s.summary;
    }
    for (const StageOutcome& s :
         pipeline.Run(Area(), Dir() / "single", {}, NullProgress()).stages) {
      single_[s.name] = s.summary;
    }
  }
  static void TearDownTestSuite() {
    merged_.clear();
    single_.clear();
    delete dir_;
    dir_ = nullptr;
  }

  static const fs::path& Dir() { return dir_->path(); }
  static Dataset Area() { return Dataset::Open(Dir() / "area.json"); }
  static void WriteArea(const fs::path& file, const std::vector<std::string>& drives) {
    nlohmann::json j = {
        {"format", "semap-area"}, {"version", 1}, {"drives", nlohmann::json::array()}};
    for (const std::string& d : drives) j["drives"].push_back({{"dataset", d}});
    WriteTextFileAtomically(file, j.dump());
  }
  // The drives' own poses, the area's world frame; labels from the ground truth.
  static PipelineConfig Config() {
    PipelineConfig config;
    config.given_poses = true;
    return config;
  }
  static bool SameBytes(const fs::path& a, const fs::path& b) {
    return ReadFileBytes(Dir() / a) == ReadFileBytes(Dir() / b);
  }

  static inline testing::ScratchDir* dir_ = nullptr;
  static inline std::map<std::string, nlohmann::json> merged_, single_;
};

TEST_F(AreaTest, TheDriveBackSharesTheWorldAndItsFrame) {
  EXPECT_TRUE(SameBytes("fwd/world/world_mesh.ply", "back/world/world_mesh.ply"));
  const Dataset fwd = Dataset::Open(Dir() / "fwd");
  const Dataset back = Dataset::Open(Dir() / "back");
  // Its first frame is the street's last, turned round and one 3.5 m lane to the left.
  const Pose& last = fwd.poses().back();
  const Pose& first = back.poses().front();
  EXPECT_NEAR((first.translation() - last * Vec3(-3.5, 0, 0)).norm(), 0, 1e-6);
  EXPECT_NEAR(first.linear().col(2).dot(last.linear().col(2)), -1, 1e-9);
  const Dataset area = Area();
  ASSERT_EQ(area.size(), 2 * kFrames);
  ASSERT_EQ(area.drives().size(), 2u);
  EXPECT_EQ(area.drives()[1].first, kFrames);
  EXPECT_EQ(area.DriveRange(kFrames - 1), std::make_pair(0, kFrames));
  EXPECT_EQ(area.DriveRange(kFrames), std::make_pair(kFrames, 2 * kFrames));
  EXPECT_TRUE(area.world_mesh().has_value());  // both drives' world: the area is scored on it
}

TEST_F(AreaTest, PerFrameStagesKeepToEachDrive) {
  // The multi-view depth test of a drive's last frame takes no neighbour of the next drive: the
  // area's maps are its drives' own, byte for byte, at the junction too.
  for (int frame : {0, kFrames - 1}) {
    SCOPED_TRACE(frame);
    EXPECT_TRUE(SameBytes("single/depth/" + FrameStem(frame) + ".pfm",
                          "p_fwd/depth/" + FrameStem(frame) + ".pfm"));
    EXPECT_TRUE(SameBytes("single/depth/" + FrameStem(kFrames + frame) + ".pfm",
                          "p_back/depth/" + FrameStem(frame) + ".pfm"));
    EXPECT_TRUE(SameBytes("single/depth/" + FrameStem(kFrames + frame) + ".sigma.pfm",
                          "merged/depth/" + FrameStem(kFrames + frame) + ".sigma.pfm"));
  }
  // Driven twice the same way, the drives' frames at the junction face the same street: the
  // first drive's last map would find the second drive's first maps in view (measured: they
  // change it), were they its neighbours.
  WriteArea(Dir() / "revisit.json", {"fwd", "fwd2"});
  PipelineOptions depth;
  depth.only = {"depth"};
  MakeDefaultPipeline(Config()).Run(Dataset::Open(Dir() / "revisit.json"), Dir() / "revisit", depth,
                                    NullProgress());
  for (int frame : {kFrames - 2, kFrames - 1}) {
    EXPECT_TRUE(SameBytes("revisit/depth/" + FrameStem(frame) + ".pfm",
                          "p_fwd/depth/" + FrameStem(frame) + ".pfm"))
        << frame;
  }
  EXPECT_TRUE(SameBytes("revisit/depth/" + FrameStem(kFrames) + ".pfm", "p_fwd/depth/000000.pfm"));
  // Fusion starts each drive afresh: the jump to the next drive's first frame skips nothing.
  EXPECT_EQ(single_["fusion"]["skipped"], 0);
  EXPECT_EQ(single_["fusion"]["frames"], 2 * kFrames);
  // Odometry has no shared frame to give: each drive's starts at its own first pose.
  EXPECT_TRUE(single_["odometry"].contains("skipped"));
  EXPECT_THROW(RunOdometry(Area(), {}, NullProgress()), Error);
  // Each drive's path, not the jump between them.
  const double fwd = PathLength(Dataset::Open(Dir() / "fwd").poses());
  EXPECT_NEAR(single_["check"]["path_m"].get<double>(), std::round(2 * fwd), 1);
}

TEST_F(AreaTest, TheMergedGroundMapIsTheAreaRunsAndCoversBothDrives) {
  EXPECT_TRUE(SameBytes("merged/groundmap/map_labels.png", "single/groundmap/map_labels.png"));
  EXPECT_TRUE(SameBytes("merged/groundmap/confidence.png", "single/groundmap/confidence.png"));
  for (const char* key : {"observed_cells", "global_pct", "top_down_pct", "shadow_pct"}) {
    EXPECT_EQ(merged_["groundmap"][key], single_["groundmap"][key]) << key;
  }
  // The drive back sees the street's other side: the area observes more than either drive.
  const Project fwd = Project::Open(Dir() / "p_fwd");
  const Project back = Project::Open(Dir() / "p_back");
  const int area_cells = merged_["groundmap"]["observed_cells"].get<int>();
  EXPECT_GT(area_cells, fwd.FindStage("groundmap")->summary["observed_cells"].get<int>());
  EXPECT_GT(area_cells, back.FindStage("groundmap")->summary["observed_cells"].get<int>());
}

TEST_F(AreaTest, TheMergedMeshIsOneSurfaceWhereTheDrivesOverlap) {
  EXPECT_NEAR(merged_["fusion"]["accuracy_pct"].get<double>(),
              single_["fusion"]["accuracy_pct"].get<double>(), 0.5);
  EXPECT_NEAR(merged_["fusion"]["completeness_pct"].get<double>(),
              single_["fusion"]["completeness_pct"].get<double>(), 0.5);
  const double faces = single_["fusion"]["faces"].get<double>();
  EXPECT_NEAR(merged_["fusion"]["faces"].get<double>(), faces, 1e-3 * faces);
  // Both drives see the road between them: fused once, the area has fewer faces than the
  // drives' meshes together (measured with 30-frame drives: 9 % fewer).
  const Project fwd = Project::Open(Dir() / "p_fwd");
  const Project back = Project::Open(Dir() / "p_back");
  EXPECT_LT(faces, 0.97 * (fwd.FindStage("fusion")->summary["faces"].get<double>() +
                           back.FindStage("fusion")->summary["faces"].get<double>()));
}

TEST_F(AreaTest, TheMergedOctreeMatchesTheAreaRun) {
  for (const char* key : {"occupied_near_surface_pct", "free_off_surface_pct"}) {
    EXPECT_NEAR(merged_["octree"][key].get<double>(), single_["octree"][key].get<double>(), 0.5)
        << key;
  }
  EXPECT_NEAR(merged_["octree"]["occupied_leaves"].get<double>(),
              single_["octree"]["occupied_leaves"].get<double>(),
              0.01 * single_["octree"]["occupied_leaves"].get<double>());
}

TEST_F(AreaTest, AnAreaRunsAsSegmentsAcrossTheJunctionOfItsDrives) {
  // Segments of the area itself, one of them over the end of one drive and the start of the
  // next; the area has no poses file of its own (its drives have).
  const Pipeline pipeline = MakeDefaultPipeline(Config());
  PipelineOptions only;
  only.only = {"depth", "groundmap"};
  const int split = kFrames + 5, context = 4;
  const Dataset area = Area();
  pipeline.Run(area.Segment(0, split + context, 0, split), Dir() / "s0", only, NullProgress());
  pipeline.Run(area.Segment(split - context, 2 * kFrames, split, 2 * kFrames), Dir() / "s1", only,
               NullProgress());
  PipelineOptions merge = only;
  merge.merge_from = {Dir() / "s0", Dir() / "s1"};
  pipeline.Run(area, Dir() / "segmented", merge, NullProgress());
  EXPECT_TRUE(SameBytes("segmented/groundmap/map_labels.png", "single/groundmap/map_labels.png"));
  for (int frame : {kFrames - 1, kFrames, split - 1, split}) {
    EXPECT_TRUE(SameBytes("segmented/depth/" + FrameStem(frame) + ".pfm",
                          "single/depth/" + FrameStem(frame) + ".pfm"))
        << frame;
  }
}

TEST_F(AreaTest, AnAreaMergeNeedsEveryDriveOnItsAreaPoses) {
  const Pipeline pipeline = MakeDefaultPipeline(Config());
  PipelineOptions merge;
  merge.merge_from = {Dir() / "p_fwd"};
  EXPECT_THROW(pipeline.Run(Area(), Dir() / "partial", merge, NullProgress()), Error);
  // A project of a drive that is not in the area.
  WriteArea(Dir() / "fwd_only.json", {"fwd"});
  merge.merge_from = {Dir() / "p_back"};
  try {
    pipeline.Run(Dataset::Open(Dir() / "fwd_only.json"), Dir() / "other", merge, NullProgress());
    ADD_FAILURE() << "merged a drive of another area";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not of"), std::string::npos) << e.what();
  }
}

TEST_F(AreaTest, AnAreaFileOfDrivesThatDoNotFitIsRefusedByName) {
  SynthOptions other = testing::SmallStreetOptions(4);
  other.fx = 200;  // another camera
  WriteSynthSequence(other, Dir() / "other_camera", NullProgress());
  WriteArea(Dir() / "mixed.json", {"fwd", "other_camera"});
  try {
    Dataset::Open(Dir() / "mixed.json");
    ADD_FAILURE() << "opened an area of two cameras";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("drives[1]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("another camera"), std::string::npos) << e.what();
  }
  WriteArea(Dir() / "twice.json", {"fwd", "back", "./fwd"});
  EXPECT_THROW(Dataset::Open(Dir() / "twice.json"), Error);
  WriteArea(Dir() / "missing.json", {"fwd", "nowhere"});
  EXPECT_THROW(Dataset::Open(Dir() / "missing.json"), Error);
  WriteTextFileAtomically(Dir() / "empty.json",
                          R"({"format": "semap-area", "version": 1, "drives": []})");
  EXPECT_THROW(Dataset::Open(Dir() / "empty.json"), Error);
  // The area's poses are its drives': they are set in the file, not replaced whole.
  Dataset area = Area();
  EXPECT_THROW(area.UsePoses(Dir() / "fwd/poses/00.txt"), Error);
}

TEST_F(AreaTest, AWorkflowMergesAnAreasDrivesOnTheirOwnPoses) {
  WorkflowOptions options;
  options.segment_frames = kFrames;
  options.semap = "/usr/bin/semap";
  options.areas = {{"street", {"fwd", (Dir() / "back").string()}}};  // by name or by path
  const fs::path dir = Dir() / "workflow";
  const std::vector<std::string> files =
      WriteWorkflow({Dir() / "fwd", Dir() / "back", Dir() / "fwd2"}, options, dir);
  EXPECT_NE(std::find(files.begin(), files.end(), "areas/street.json"), files.end());
  const Dataset area = Dataset::Open(dir / "areas/street.json");
  ASSERT_EQ(area.drives().size(), 2u);
  EXPECT_EQ(fs::absolute(area.drives()[1].root), fs::absolute(Dir() / "back"));
  const std::string config = ReadFileBytes(dir / "config.yaml");
  EXPECT_NE(config.find("drives: [\"fwd\", \"back\"]"), std::string::npos) << config;
  // The area's drives run on their datasets' poses; the drive outside it on its odometry.
  const auto drive = [&](const std::string& name) {
    const size_t at = config.find("\n  \"" + name + "\":\n");
    return config.substr(at, config.find("segments:", at) - at);
  };
  EXPECT_NE(drive("fwd").find("given_poses: true"), std::string::npos) << config;
  EXPECT_NE(drive("back").find("given_poses: true"), std::string::npos) << config;
  EXPECT_EQ(drive("fwd2").find("given_poses"), std::string::npos) << config;
  const auto refused = [&](std::vector<std::string> drives) {
    options.areas = {{"street", std::move(drives)}};
    return testing::ErrorOf([&] { WriteWorkflow({Dir() / "fwd", Dir() / "back"}, options, dir); });
  };
  EXPECT_NE(refused({"fwd", "elsewhere"}).find("'elsewhere' is none of the drives"),
            std::string::npos);
  EXPECT_NE(refused({"fwd"}).find("two drives"), std::string::npos);
  EXPECT_NE(refused({"fwd", "back", "fwd"}).find("twice"), std::string::npos);
}

}  // namespace
}  // namespace semap
