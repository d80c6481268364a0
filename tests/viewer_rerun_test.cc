// The viewer runs a project with the project's own options: after `semap demo` on the command
// line, "Run all stages" from the viewer's stage runner re-runs nothing (the demo's models,
// octree range and every stage's options come back from the manifest).
#include <gtest/gtest.h>

#include <QCoreApplication>
#include <QSignalSpy>

#include "pipeline/default_pipeline.h"
#include "testing.h"
#include "ui/workspace/stage_runner.h"

namespace semap {
namespace {

TEST(ViewerRerun, TheDemoRunFromTheViewerReusesEveryStage) {
  int argc = 1;
  char name[] = "semap_viewer_rerun_tests";
  char* argv[] = {name, nullptr};
  QCoreApplication app(argc, argv);
  testing::ScratchDir dir;
  const std::filesystem::path project = dir / "demo";
  const testing::CommandResult demo = testing::RunCommand(
      std::string(SEMAP_BINARY) + " demo --no-area --frames 12 --out " + project.string());
  ASSERT_EQ(demo.exit_code, 0) << demo.output;

  const PipelineConfig config = ui::ProjectRunConfig(project);
  EXPECT_FALSE(config.label_model.empty());  // the demo's trained models
  EXPECT_FALSE(config.recursive_model.empty());
  EXPECT_EQ(config.octree.max_depth_m, config.fusion.tsdf.max_depth_m);  // the demo's range
  EXPECT_FALSE(config.given_poses);
  ui::StageRunner runner;
  QSignalSpy finished(&runner, &ui::StageRunner::Finished);
  runner.Start(QString::fromStdString((project / "dataset").string()),
               QString::fromStdString(project.string()), {}, config);
  ASSERT_TRUE(finished.wait(120000));
  ASSERT_TRUE(finished.at(0).at(0).toBool()) << finished.at(0).at(1).toString().toStdString();
  ASSERT_TRUE(runner.summary());
  EXPECT_EQ(runner.summary()->stages.size(), 10u);
  for (const StageOutcome& stage : runner.summary()->stages) {
    EXPECT_TRUE(stage.reused) << stage.name << " ran again";
  }
}

}  // namespace
}  // namespace semap
