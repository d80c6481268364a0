#include "ui/workspace/command_stack.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <random>

#include "ui/workspace/patch_command.h"

namespace semap::ui {
namespace {

bool Same(const cv::Mat& a, const cv::Mat& b) { return cv::countNonZero(a != b) == 0; }

std::unique_ptr<Command> Edit(const std::string& name, cv::Mat& image, ImagePatch patch,
                              std::uint64_t merge_key = 0) {
  return std::make_unique<PatchCommand>(name, std::vector<PatchCommand::Part>{{&image, patch}},
                                        merge_key);
}

// A random edit of a label image: a rectangle or a scatter of pixels set to one value.
ImagePatch RandomEdit(const cv::Mat& image, std::mt19937& rng) {
  std::vector<std::int32_t> pixels;
  if (rng() % 2 == 0) {
    const int x = static_cast<int>(rng() % image.cols), y = static_cast<int>(rng() % image.rows);
    const int w = 1 + static_cast<int>(rng() % 12), h = 1 + static_cast<int>(rng() % 12);
    for (int r = y; r < std::min(image.rows, y + h); ++r) {
      for (int c = x; c < std::min(image.cols, x + w); ++c) pixels.push_back(r * image.cols + c);
    }
  } else {
    for (int i = 0; i < 40; ++i) pixels.push_back(static_cast<std::int32_t>(rng() % image.total()));
  }
  return ImagePatch::Fill(image, pixels, static_cast<std::uint16_t>(rng() % 6));
}

// 1,000 random sequences of do (some merged into the step before, as a stroke's segments),
// undo, redo, save points and a small memory cap. The model keeps every step ever kept on the
// timeline, dropped ones included: replaying the first `position` of them from the start must
// give the image byte for byte, the stack must hold no more than its cap, and the clean flag
// must be true exactly when the image is the one last saved and still reachable.
TEST(CommandStackTest, RandomDoUndoRedoEqualsReplayingTheSurvivingSteps) {
  std::mt19937 rng(2026);
  for (int sequence = 0; sequence < 1000; ++sequence) {
    const cv::Mat start = [&] {
      cv::Mat m(24, 32, CV_8UC1);
      cv::randu(m, 0, 6);
      return m;
    }();
    cv::Mat image = start.clone();
    const std::size_t cap = 2000 + rng() % 6000;
    CommandStack stack(cap);
    std::vector<std::vector<ImagePatch>> timeline;  // steps, each the parts merged into it
    std::size_t position = 0;
    std::optional<cv::Mat> saved = image.clone();
    std::uint64_t stroke = 0;
    bool last_was_push = false;
    for (int op = 0; op < 60; ++op) {
      const int choice = static_cast<int>(rng() % 10);
      if (choice < 5) {
        const bool merge = last_was_push && stroke != 0 && rng() % 2 == 0;
        if (!merge) stroke = rng() % 3 == 0 ? 0 : rng() | 1;
        ImagePatch patch = RandomEdit(image, rng);
        stack.Push(Edit("edit", image, patch, stroke));
        timeline.resize(position);  // the undone steps are gone
        // Merged when the stack's history did not grow.
        if (stack.undo_count() + stack.dropped() == position && position > 0) {
          ASSERT_TRUE(merge) << "a step merged that was not part of a stroke";
          timeline.back().push_back(std::move(patch));  // merged into the newest step
        } else {
          timeline.push_back({std::move(patch)});
          ++position;
        }
        last_was_push = true;
      } else if (choice < 7) {
        if (stack.CanUndo()) --position;
        stack.Undo();
        last_was_push = false;
      } else if (choice < 9) {
        if (stack.CanRedo()) ++position;
        stack.Redo();
        last_was_push = false;
      } else {
        stack.SetClean();
        saved = image.clone();
        last_was_push = false;
      }
      ASSERT_TRUE(stack.bytes() <= cap || stack.undo_count() + stack.redo_count() == 1)
          << stack.bytes() << " bytes held, cap " << cap;
      ASSERT_EQ(stack.undo_count() + stack.dropped(), position) << sequence << " " << op;
      ASSERT_EQ(stack.undo_count() + stack.redo_count() + stack.dropped(), timeline.size());
      cv::Mat replay = start.clone();
      for (std::size_t i = 0; i < position; ++i) {
        for (const ImagePatch& part : timeline[i]) part.Apply(replay);
      }
      ASSERT_TRUE(Same(replay, image)) << "sequence " << sequence << ", op " << op;
      if (stack.IsClean()) {
        ASSERT_TRUE(saved && Same(*saved, image));
      }
    }
    // Undoing everything the stack still holds returns to the state before its oldest step.
    while (stack.CanUndo()) stack.Undo();
    cv::Mat oldest = start.clone();
    for (std::size_t i = 0; i < stack.dropped(); ++i) {
      for (const ImagePatch& part : timeline[i]) part.Apply(oldest);
    }
    ASSERT_TRUE(Same(oldest, image)) << sequence;
  }
}

TEST(CommandStackTest, MemoryCapDropsTheOldestStepsFirst) {
  cv::Mat image(100, 100, CV_8UC1, cv::Scalar(0));
  CommandStack stack(20'000);
  std::vector<std::int32_t> row;
  for (int i = 0; i < 100; ++i) row.push_back(i);
  for (int r = 0; r < 100; ++r) {
    for (std::int32_t& p : row) p = r * 100 + p % 100;
    stack.Push(Edit("row", image, ImagePatch::Fill(image, row, 1)));
    ASSERT_LE(stack.bytes(), stack.max_bytes());
  }
  EXPECT_GT(stack.dropped(), 0u);
  EXPECT_EQ(stack.undo_count() + stack.dropped(), 100u);
  // The newest rows are still undoable, the oldest are not.
  while (stack.CanUndo()) stack.Undo();
  EXPECT_EQ(image.at<uint8_t>(99, 50), 0);
  EXPECT_EQ(image.at<uint8_t>(0, 50), 1);
}

TEST(CommandStackTest, CleanStateFollowsSavingUndoAndRedo) {
  cv::Mat image(4, 4, CV_8UC1, cv::Scalar(0));
  CommandStack stack;
  int changes = 0;
  stack.on_changed = [&] { ++changes; };
  EXPECT_TRUE(stack.IsClean());
  stack.Push(Edit("a", image, ImagePatch::Fill(image, {0}, 1)));
  EXPECT_FALSE(stack.IsClean());
  stack.SetClean();
  EXPECT_TRUE(stack.IsClean());
  stack.Undo();
  EXPECT_FALSE(stack.IsClean());
  stack.Redo();
  EXPECT_TRUE(stack.IsClean());
  EXPECT_EQ(stack.UndoName(), "a");
  // An edit after saving, undone: back at the saved state.
  stack.Push(Edit("c", image, ImagePatch::Fill(image, {2}, 3)));
  EXPECT_FALSE(stack.IsClean());
  stack.Undo();
  EXPECT_TRUE(stack.IsClean());
  // Undo, then a new edit: the saved state can no longer be reached.
  stack.Undo();
  stack.Push(Edit("b", image, ImagePatch::Fill(image, {1}, 2)));
  EXPECT_FALSE(stack.IsClean());
  stack.Undo();
  EXPECT_FALSE(stack.IsClean());
  EXPECT_GE(changes, 7);
}

TEST(CommandStackTest, OneStrokeIsOneStep) {
  cv::Mat image(10, 10, CV_8UC1, cv::Scalar(0));
  CommandStack stack;
  for (int i = 0; i < 10; ++i) {
    stack.Push(Edit("brush", image, ImagePatch::Fill(image, {i * 10 + i}, 3), 42));
  }
  EXPECT_EQ(stack.undo_count(), 1u);
  EXPECT_EQ(cv::countNonZero(image), 10);
  stack.Undo();
  EXPECT_EQ(cv::countNonZero(image), 0);
  stack.Redo();
  EXPECT_EQ(cv::countNonZero(image), 10);
}

}  // namespace
}  // namespace semap::ui
