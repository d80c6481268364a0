#include "pipeline/pipeline.h"

#include <gtest/gtest.h>

#include <optional>

#include "core/error.h"
#include "io/image_io.h"
#include "pipeline/check_stage.h"
#include "testing.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

fs::path MakeSequence(const fs::path& dir, int frames) {
  testing::WriteFile(dir / "calib.txt",
                     "P0: 500 0 32 0 0 500 16 0 0 0 1 0\nP1: 500 0 32 -250 0 500 16 0 0 0 1 0\n");
  for (int i = 0; i < frames; ++i) {
    char name[16];
    std::snprintf(name, sizeof(name), "%06d.png", i);
    WriteImage(dir / "image_0" / name, cv::Mat(32, 64, CV_8UC1, cv::Scalar(i)));
    WriteImage(dir / "image_1" / name, cv::Mat(32, 64, CV_8UC1, cv::Scalar(i)));
  }
  return dir;
}

// Counts its runs; its options are settable to test cache invalidation.
class CountingStage : public Stage {
 public:
  CountingStage(int* runs, int option) : runs_(runs), option_(option) {}
  std::string name() const override { return "count"; }
  std::string description() const override { return "counts"; }
  nlohmann::json options() const override { return {{"option", option_}}; }
  std::vector<std::string> inputs() const override { return {"check"}; }
  StageRecord Run(StageContext& context) override {
    ++*runs_;
    StageRecord r;
    r.summary = {{"bad", BadFrames(context.project).size()}};
    return r;
  }

 private:
  int* runs_;
  int option_;
};

Pipeline MakePipeline(int* runs, int option) {
  Pipeline p;
  p.Add(std::make_unique<CheckStage>());
  p.Add(std::make_unique<CountingStage>(runs, option));
  return p;
}

TEST(Pipeline, CachesStagesAndRerunsWhatChanged) {
  testing::ScratchDir dir;
  const Dataset dataset = Dataset::Open(MakeSequence(dir / "seq", 4));
  int runs = 0;
  const auto first = MakePipeline(&runs, 1).Run(dataset, dir / "proj", {}, NullProgress());
  EXPECT_EQ(runs, 1);
  EXPECT_FALSE(first.stages[0].reused);
  const auto second = MakePipeline(&runs, 1).Run(dataset, dir / "proj", {}, NullProgress());
  EXPECT_EQ(runs, 1);
  EXPECT_TRUE(second.stages[0].reused);
  EXPECT_TRUE(second.stages[1].reused);
  MakePipeline(&runs, 2).Run(dataset, dir / "proj", {}, NullProgress());
  EXPECT_EQ(runs, 2);  // options changed
  MakePipeline(&runs, 2).Run(dataset, dir / "proj", {.only = {"count"}, .force = true},
                             NullProgress());
  EXPECT_EQ(runs, 3);
  const Project project = Project::Open(dir / "proj");
  EXPECT_EQ(project.dataset()["frames"], 4);
  EXPECT_EQ(project.report()["check"]["frames"], 4);
  EXPECT_THROW(
      MakePipeline(&runs, 2).Run(dataset, dir / "proj", {.only = {"nope"}}, NullProgress()), Error);
}

// Reads the "count" stage's output when the pipeline has that stage (as the mesh reads the
// labels stage's, else the ground truth).
class OptionalReaderStage : public Stage {
 public:
  explicit OptionalReaderStage(int* runs) : runs_(runs) {}
  std::string name() const override { return "reader"; }
  std::string description() const override { return "reads count when present"; }
  nlohmann::json options() const override { return nlohmann::json::object(); }
  std::vector<std::string> inputs() const override { return {"check"}; }
  std::vector<std::string> optional_inputs() const override { return {"count"}; }
  StageRecord Run(StageContext&) override {
    ++*runs_;
    return {};
  }

 private:
  int* runs_;
};

TEST(Pipeline, OptionalInputInvalidatesOnlyWhenPresent) {
  testing::ScratchDir dir;
  const Dataset dataset = Dataset::Open(MakeSequence(dir / "seq", 2));
  int counts = 0, reads = 0;
  auto run = [&](std::optional<int> count_option) {
    Pipeline p;
    p.Add(std::make_unique<CheckStage>());
    if (count_option) p.Add(std::make_unique<CountingStage>(&counts, *count_option));
    p.Add(std::make_unique<OptionalReaderStage>(&reads));
    p.Run(dataset, dir / "proj", {}, NullProgress());
  };
  run(std::nullopt);
  run(std::nullopt);
  EXPECT_EQ(reads, 1);  // cached without the optional input
  run(1);
  EXPECT_EQ(reads, 2);  // the optional input appeared
  run(1);
  EXPECT_EQ(reads, 2);
  run(2);
  EXPECT_EQ(counts, 2);
  EXPECT_EQ(reads, 3);  // the optional input changed
}

TEST(Pipeline, BadFrameIsSkippedNotFatal) {
  testing::ScratchDir dir;
  MakeSequence(dir / "seq", 5);
  testing::WriteFile(dir / "seq/image_1/000002.png", "garbage");
  const Dataset dataset = Dataset::Open(dir / "seq");
  int runs = 0;
  const auto summary = MakePipeline(&runs, 1).Run(dataset, dir / "proj", {}, NullProgress());
  EXPECT_EQ(summary.stages[0].summary["bad_frames"], 1);
  EXPECT_EQ(BadFrames(Project::Open(dir / "proj")), std::vector<int>{2});
}

TEST(Pipeline, CancelLeavesNoRecordOfTheStage) {
  testing::ScratchDir dir;
  const Dataset dataset = Dataset::Open(MakeSequence(dir / "seq", 3));
  Progress progress;
  progress.Cancel();
  int runs = 0;
  EXPECT_THROW(MakePipeline(&runs, 1).Run(dataset, dir / "proj", {}, progress), Cancelled);
  EXPECT_EQ(Project::Open(dir / "proj").FindStage("check"), nullptr);
}

}  // namespace
}  // namespace semap
