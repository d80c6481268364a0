#pragma once
// The fixture of the workspace's tests on a real project (semap_workspace_project_tests, one
// process): a small synthetic street run through the pipeline once for every test case.

#include <gtest/gtest.h>

#include "core/progress.h"
#include "pipeline/default_pipeline.h"
#include "synth/sequence.h"
#include "testing.h"
#include "ui/workspace/workspace_testing.h"

namespace semap::ui {

class SmallProjectTest : public ::testing::Test {
 protected:
  // An 8-frame synthetic street at a quarter of KITTI's size through every stage that needs no
  // model (the semantic stages label from the ground truth), on the dataset's poses.
  static void SetUpTestSuite() {
    CoreTestApp();
    dir_ = new semap::testing::ScratchDir;
    SynthOptions synth;
    synth.frames = 8;
    synth.ShrinkImages(4);
    WriteSynthSequence(synth, *dir_ / "dataset", NullProgress());
    PipelineConfig config;
    config.given_poses = true;
    config.octree.max_depth_m = 12;
    MakeDefaultPipeline(config).Run(Dataset::Open(*dir_ / "dataset"), project(), {},
                                    NullProgress());
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::filesystem::path project() { return *dir_ / "project"; }

  static inline semap::testing::ScratchDir* dir_ = nullptr;
};

}  // namespace semap::ui
