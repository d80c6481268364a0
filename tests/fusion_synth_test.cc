// TSDF fusion of the synthetic street with ground-truth depth and poses, scored against the
// world mesh: accuracy (mesh vertices within 1.5 voxels of the world) and completeness (visible
// world surface within 1.5 voxels of the mesh), with tiles rolling out and back in.

#include <gtest/gtest.h>

#include "core/progress.h"
#include "eval/mesh_metrics.h"
#include "fusion/rolling_tsdf.h"
#include "io/ply.h"
#include "synth/sequence.h"
#include "testing.h"

namespace semap {
namespace {

struct FusedRun {
  MeshAccuracy accuracy;
  FusionTotals totals;
};

class FusionSynth : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SynthOptions options;
    options.frames = kFrames;
    options.seed = 5;
    sequence_ = std::make_unique<SynthSequence>(options);
    for (int i = 0; i < kFrames; ++i) {
      auto views = sequence_->Render(i);
      frames_.push_back({views.left.depth, views.left.color});
    }
  }
  static void TearDownTestSuite() {
    sequence_.reset();
    frames_.clear();
  }

  static FusedRun Fuse(const FusionOptions& options) {
    testing::ScratchDir dir;
    RollingTsdf fusion(options, dir.path());
    SurfaceSampler visible(options.tsdf.voxel_m);
    const PinholeCamera camera = sequence_->options().Camera();
    for (int i = 0; i < kFrames; ++i) {
      const Pose pose = sequence_->WorldFromLeft(i);
      EXPECT_TRUE(fusion.Integrate(frames_[i].first, frames_[i].second, camera, pose).fused);
      visible.Add(frames_[i].first, camera, pose, options.tsdf.max_depth_m);
    }
    FusedRun run;
    run.totals = fusion.Finish(NullProgress());
    run.accuracy = EvaluateMesh(ReadPlyMesh(dir / "mesh.ply"), sequence_->world().SceneMesh(),
                                visible.Points(), 1.5 * options.tsdf.voxel_m);
    std::printf(
        "voxel %.2f m: %zu vertices, %d tiles (%d reloads): accuracy %.2f %%, "
        "completeness %.2f %% of %lld samples\n",
        options.tsdf.voxel_m, run.totals.vertices, run.totals.tiles, run.totals.tile_reloads,
        run.accuracy.accuracy_pct, run.accuracy.completeness_pct,
        static_cast<long long>(run.accuracy.surface_samples));
    return run;
  }

  static constexpr int kFrames = 40;
  static std::unique_ptr<SynthSequence> sequence_;
  static std::vector<std::pair<cv::Mat, cv::Mat>> frames_;
};

std::unique_ptr<SynthSequence> FusionSynth::sequence_;
std::vector<std::pair<cv::Mat, cv::Mat>> FusionSynth::frames_;

TEST_F(FusionSynth, GroundTruthDepthAndPosesGiveAnAccurateCompleteMesh) {
  FusionOptions options;
  options.tile_m = 20;  // the 32 m drive crosses tile borders
  options.tsdf.max_depth_m = 20;
  const FusedRun tetrahedra = Fuse(options);
  EXPECT_EQ(tetrahedra.totals.tiles, 6);  // 32 m of drive and 20 m of range over 20 m tiles
  // Measured, the same on every run: 97.50 / 94.91 % (tetrahedra), 96.72 / 94.90 % (cubes); 0.3
  // points of room for float differences between CPUs.
  EXPECT_NEAR(tetrahedra.accuracy.accuracy_pct, 97.50, 0.3);
  EXPECT_NEAR(tetrahedra.accuracy.completeness_pct, 94.91, 0.3);
  options.mesh = MeshMethod::kCubes;
  const FusedRun cubes = Fuse(options);
  EXPECT_NEAR(cubes.accuracy.accuracy_pct, 96.72, 0.3);
  EXPECT_NEAR(cubes.accuracy.completeness_pct, 94.90, 0.3);
  EXPECT_LT(cubes.totals.vertices, tetrahedra.totals.vertices);
}

}  // namespace
}  // namespace semap
