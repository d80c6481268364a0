#include "edit/annotation_store.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <opencv2/core.hpp>
#include <random>
#include <thread>

#include "io/image_io.h"
#include "testing.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

FrameAnnotation Filled(cv::Size size, int label, int instance) {
  return {cv::Mat(size, CV_8UC1, cv::Scalar(label)), cv::Mat(size, CV_16UC1, cv::Scalar(instance))};
}

LabelOp Dab(double x, int label) {
  LabelOp op;
  op.points = {{x, 3}};
  op.label = label;
  return op;
}

TEST(AnnotationStore, WritesReadsAndJournalsAgainstTheSavedFile) {
  testing::ScratchDir dir;
  const AnnotationStore store(ProjectLayout(dir.path()), LabelSet::Load("road13"));
  EXPECT_FALSE(store.Read("000001", {8, 6}));
  store.AppendJournal("000001", Dab(1, 2));
  store.AppendJournal("000001", LabelOp{.kind = LabelOp::Kind::kUndo});
  const std::vector<LabelOp> ops = store.ReadJournal("000001");
  ASSERT_EQ(ops.size(), 2u);
  EXPECT_EQ(ops[0].label, 2);
  EXPECT_EQ(ops[1].kind, LabelOp::Kind::kUndo);
  // Saving drops the journal; a journal begun before an earlier save no longer applies.
  store.Write("000001", Filled({8, 6}, 4, 9));
  EXPECT_TRUE(store.ReadJournal("000001").empty());
  const auto back = store.Read("000001", {8, 6});
  ASSERT_TRUE(back);
  EXPECT_EQ(back->labels.at<uint8_t>(5, 7), 4);
  EXPECT_EQ(back->instances.at<uint16_t>(0, 0), 9);
  store.AppendJournal("000001", Dab(2, 0));
  store.Write("000001", Filled({8, 6}, 5, 0));
  testing::WriteFile(store.layout().AnnotationJournal("000001"),
                     "{\"journal\": 1, \"base\": 12345}\n{\"op\": \"undo\"}\n");
  EXPECT_TRUE(store.ReadJournal("000001").empty());  // stale: its base is another file
  EXPECT_NE(testing::ErrorOf([&] {
              store.Read("000001", {9, 6});
            }).find("the frame is 9x6"),
            std::string::npos);
  // Status round-trips and refuses another label set.
  store.WriteStatus({{"000001", FrameStatus::kDone}, {"000002", FrameStatus::kInProgress}});
  EXPECT_EQ(store.ReadStatus().at("000001"), FrameStatus::kDone);
  const AnnotationStore other(ProjectLayout(dir.path()), LabelSet::Load("camvid11"));
  EXPECT_NE(testing::ErrorOf([&] { other.ReadStatus(); }).find("road13"), std::string::npos);
}

TEST(AnnotationStore, ATornLastJournalLineIsTheOpThatNeverCounted) {
  testing::ScratchDir dir;
  const AnnotationStore store(ProjectLayout(dir.path()), LabelSet::Load("road13"));
  store.AppendJournal("a", Dab(1, 1));
  store.AppendJournal("a", Dab(2, 2));
  const fs::path journal = store.layout().AnnotationJournal("a");
  const std::string bytes = testing::ReadFile(journal);
  testing::WriteFile(journal, bytes + "{\"op\": \"brush\", \"poi");
  EXPECT_EQ(store.ReadJournal("a").size(), 2u);
}

// A child process saves two different annotations of a frame in turn, and journals, until it is
// killed at a random moment (20 trials). The files are then always one complete annotation or
// the other, never a mix or a broken PNG, and the journal's complete lines read back.
TEST(AnnotationStore, KilledDuringSavesLeavesTheOldOrTheNewFile) {
  testing::ScratchDir dir;
  const LabelSet labels = LabelSet::Load("road13");
  const AnnotationStore store(ProjectLayout(dir.path()), labels);
  const cv::Size size(1241, 376);
  const FrameAnnotation a = Filled(size, 1, 11), b = Filled(size, 4, 44);
  store.Write("000000", a);
  std::mt19937 rng(5);
  int saw_a = 0, saw_b = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      for (int i = 0;; ++i) {
        store.AppendJournal("000000", Dab(i % 100, 2));
        store.Write("000000", i % 2 == 0 ? b : a);
      }
    }
    std::this_thread::sleep_for(std::chrono::microseconds(2000 + rng() % 40000));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    const auto saved = store.Read("000000", size);
    ASSERT_TRUE(saved) << trial;
    const int label = saved->labels.at<uint8_t>(0, 0);
    ASSERT_TRUE(label == 1 || label == 4) << trial;
    EXPECT_EQ(cv::countNonZero(saved->labels != label), 0) << trial;
    // Instances are written first: they may be one save ahead of the labels, never torn.
    const int instance = saved->instances.at<uint16_t>(0, 0);
    EXPECT_TRUE(instance == 11 || instance == 44) << trial;
    EXPECT_EQ(cv::countNonZero(saved->instances != instance), 0) << trial;
    (label == 1 ? saw_a : saw_b)++;
    EXPECT_NO_THROW(store.ReadJournal("000000")) << trial;
    store.Write("000000", a);
  }
  std::printf("killed during saves: %d times the old labels, %d the new\n", saw_a, saw_b);
}

}  // namespace
}  // namespace semap
