#include "pipeline/pipeline.h"

#include <gtest/gtest.h>

#include <optional>
#include <set>

#include "core/error.h"
#include "pipeline/check_stage.h"
#include "testing.h"
#include "tiny_sequence.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

using testing::WriteTinySequence;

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
  const Dataset dataset = Dataset::Open(WriteTinySequence(dir / "seq", 4));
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
  const Dataset dataset = Dataset::Open(WriteTinySequence(dir / "seq", 2));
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
  WriteTinySequence(dir / "seq", 5);
  testing::WriteFile(dir / "seq/image_1/000002.png", "garbage");
  const Dataset dataset = Dataset::Open(dir / "seq");
  int runs = 0;
  const auto summary = MakePipeline(&runs, 1).Run(dataset, dir / "proj", {}, NullProgress());
  EXPECT_EQ(summary.stages[0].summary["bad_frames"], 1);
  EXPECT_EQ(BadFrames(Project::Open(dir / "proj")), std::vector<int>{2});
}

TEST(Pipeline, CancelLeavesNoRecordOfTheStage) {
  testing::ScratchDir dir;
  const Dataset dataset = Dataset::Open(WriteTinySequence(dir / "seq", 3));
  Progress progress;
  progress.Cancel();
  int runs = 0;
  EXPECT_THROW(MakePipeline(&runs, 1).Run(dataset, dir / "proj", {}, progress), Cancelled);
  EXPECT_EQ(Project::Open(dir / "proj").FindStage("check"), nullptr);
}

// Stages in a chain after "check": each needs the one before it.
class ChainStage : public Stage {
 public:
  ChainStage(std::string name, std::string input, std::vector<std::string>* ran)
      : name_(std::move(name)), input_(std::move(input)), ran_(ran) {}
  std::string name() const override { return name_; }
  std::string description() const override { return "a link"; }
  nlohmann::json options() const override { return nlohmann::json::object(); }
  std::vector<std::string> inputs() const override { return {input_}; }
  StageRecord Run(StageContext&) override {
    ran_->push_back(name_);
    return {};
  }

 private:
  std::string name_, input_;
  std::vector<std::string>* ran_;
};

// Issue 21 / 23 B5: --only runs the named stages and what they need, never what comes after.
TEST(Pipeline, OnlyRunsTheNamedStagesAndTheInputsTheyNeed) {
  testing::ScratchDir dir;
  const Dataset dataset = Dataset::Open(WriteTinySequence(dir / "seq", 2));
  std::vector<std::string> ran;
  Pipeline p;
  p.Add(std::make_unique<CheckStage>());
  p.Add(std::make_unique<ChainStage>("a", "check", &ran));
  p.Add(std::make_unique<ChainStage>("b", "a", &ran));
  p.Add(std::make_unique<ChainStage>("side", "check", &ran));
  p.Add(std::make_unique<ChainStage>("c", "b", &ran));
  EXPECT_EQ(p.Selected({"b"}), (std::set<std::string>{"check", "a", "b"}));
  const PipelineSummary first = p.Run(dataset, dir / "proj", {.only = {"b"}}, NullProgress());
  EXPECT_EQ(ran, (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(first.stages.size(), 3u);  // check, a, b; nothing of side or c
  EXPECT_EQ(first.stages.back().name, "b");
  const Project project = Project::Open(dir / "proj");
  EXPECT_EQ(project.FindStage("c"), nullptr);
  // Asking for c later runs only c: a and b are valid. The plan says so before the run.
  using Action = StagePlan::Action;
  std::vector<Action> actions;
  for (const StagePlan& step : p.Plan(dataset, &project, {.only = {"c"}})) {
    actions.push_back(step.action);
  }
  EXPECT_EQ(actions, (std::vector<Action>{Action::kReuse, Action::kReuse, Action::kReuse,
                                          Action::kNotRun, Action::kRun}));
  ran.clear();
  p.Run(dataset, dir / "proj", {.only = {"c"}}, NullProgress());
  EXPECT_EQ(ran, std::vector<std::string>{"c"});
  // A full run then adds what is missing.
  ran.clear();
  p.Run(dataset, dir / "proj", {}, NullProgress());
  EXPECT_EQ(ran, std::vector<std::string>{"side"});
}

// Writes out.txt = its option into its folder, then cancels or fails when asked to.
class WritingStage : public Stage {
 public:
  enum class End { kFinish, kCancel, kFail };
  WritingStage(std::string text, End end) : text_(std::move(text)), end_(end) {}
  std::string name() const override { return "write"; }
  std::string description() const override { return "writes"; }
  nlohmann::json options() const override { return {{"text", text_}}; }
  std::vector<std::string> inputs() const override { return {"check"}; }
  StageRecord Run(StageContext& context) override {
    testing::WriteFile(context.project.StageDir(name()) / "out.txt", text_);
    if (end_ == End::kCancel) {
      context.progress.Cancel();
      context.progress.ThrowIfCancelled();
    }
    if (end_ == End::kFail) throw Error("the stage failed");
    StageRecord r;
    r.outputs = {context.project.layout().Relative(context.project.StageDir(name()) / "out.txt")};
    return r;
  }

 private:
  std::string text_;
  End end_;
};

// Issue 23 B4: a cancelled or failed re-run keeps the previous outputs and their record.
TEST(Pipeline, CancelOrFailureKeepsThePreviousOutputsAndRecord) {
  testing::ScratchDir dir;
  const Dataset dataset = Dataset::Open(WriteTinySequence(dir / "seq", 2));
  const auto run = [&](const std::string& text, WritingStage::End end) {
    Pipeline p;
    p.Add(std::make_unique<CheckStage>());
    p.Add(std::make_unique<WritingStage>(text, end));
    Progress progress;
    p.Run(dataset, dir / "proj", {}, progress);
  };
  run("first", WritingStage::End::kFinish);
  const Project before = Project::Open(dir / "proj");
  ASSERT_NE(before.FindStage("write"), nullptr);
  EXPECT_EQ(before.FindStage("write")->outputs, std::vector<std::string>{"write/out.txt"});
  EXPECT_THROW(run("second", WritingStage::End::kCancel), Cancelled);
  EXPECT_THROW(run("third", WritingStage::End::kFail), Error);
  const Project after = Project::Open(dir / "proj");
  ASSERT_NE(after.FindStage("write"), nullptr);
  EXPECT_EQ(after.FindStage("write")->key, before.FindStage("write")->key);
  EXPECT_EQ(testing::ReadFile(dir / "proj/write/out.txt"), "first");
  EXPECT_FALSE(fs::exists(dir / "proj" / ProjectLayout::kStaging));
  // A finished re-run replaces them.
  run("fourth", WritingStage::End::kFinish);
  EXPECT_EQ(testing::ReadFile(dir / "proj/write/out.txt"), "fourth");
  EXPECT_NE(Project::Open(dir / "proj").FindStage("write")->key, before.FindStage("write")->key);
  EXPECT_FALSE(fs::exists(dir / "proj" / ProjectLayout::kStaging));
}

// A killed run leaves its staging folder; the next run of the stage starts from an empty one.
TEST(Pipeline, LeftoversOfAKilledRunAreRemoved) {
  testing::ScratchDir dir;
  const Dataset dataset = Dataset::Open(WriteTinySequence(dir / "seq", 2));
  const fs::path project = dir / "proj";
  testing::WriteFile(project / ProjectLayout::kStaging / "write" / ".out.txt.partial-1", "x");
  // Killed inside the manifest's write, and a stage that will not run again (not in the run).
  testing::WriteFile(project / ".manifest.partial-2.json", "{");
  testing::WriteFile(project / ProjectLayout::kStaging / "octree" / "octree.sot", "x");
  // The viewer's, which may be being written while the run goes on: kept.
  const fs::path viewer = ProjectLayout(project).AnnotationsDir() / ".status.partial-3.json";
  testing::WriteFile(viewer, "{");
  Pipeline p;
  p.Add(std::make_unique<CheckStage>());
  p.Add(std::make_unique<WritingStage>("text", WritingStage::End::kFinish));
  p.Run(dataset, project, {}, NullProgress());
  EXPECT_FALSE(fs::exists(project / ProjectLayout::kStaging));
  EXPECT_FALSE(fs::exists(project / "write/.out.txt.partial-1"));
  EXPECT_FALSE(fs::exists(project / ".manifest.partial-2.json"));
  EXPECT_TRUE(fs::exists(viewer));
  EXPECT_TRUE(fs::exists(project / "write/out.txt"));
}

// A folder's fingerprint changes when a file in it is added, rewritten or removed.
TEST(Pipeline, AFolderFingerprintSeesEveryFile) {
  testing::ScratchDir dir;
  const nlohmann::json none = FolderFingerprint(dir / "labels");
  fs::create_directories(dir / "labels");
  testing::WriteFile(dir / "labels/000000.png", "a");
  const nlohmann::json one = FolderFingerprint(dir / "labels");
  EXPECT_NE(one, none);
  testing::WriteFile(dir / "labels/000001.png", "b");
  const nlohmann::json two = FolderFingerprint(dir / "labels");
  EXPECT_NE(two, one);
  testing::WriteFile(dir / "labels/000001.png", "bc");
  EXPECT_NE(FolderFingerprint(dir / "labels"), two);
  fs::remove(dir / "labels/000001.png");
  EXPECT_EQ(FolderFingerprint(dir / "labels")["files"], 1);
}

}  // namespace
}  // namespace semap
