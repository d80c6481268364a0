// Where a stage's frame labels come from (ResolveLabelSource, LabelImageFolder): the spellings
// of --labels, what each resolves to in a project, and the message when it is not there.

#include "io/frame_labels.h"

#include <gtest/gtest.h>

#include "io/image_io.h"
#include "io/project.h"
#include "small_street.h"
#include "testing.h"
#include "tiny_sequence.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

class ResolveLabelSourceTest : public testing::SmallStreetTest<3> {};

TEST_F(ResolveLabelSourceTest, EachSpellingResolvesInTheProject) {
  const Dataset street = Street();
  const fs::path project = Dir() / "project";
  const ProjectLayout layout(project);

  // A project without labels: auto and gt are the ground truth.
  for (const char* spec : {"auto", "gt"}) {
    const FrameLabelSource source = ResolveLabelSource(spec, project, street);
    EXPECT_TRUE(source.ground_truth) << spec;
    EXPECT_EQ(source.Describe(), "ground truth");
    EXPECT_EQ(source.Available({0, 1, 2}), (std::vector<int>{0, 1, 2}));
  }
  EXPECT_NE(testing::ErrorOf([&] {
              ResolveLabelSource("project", project, street);
            }).find("has no index/ or scores/ folder of frame labels"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] {
              ResolveLabelSource("annotations", project, street);
            }).find("has no hand labels yet"),
            std::string::npos);

  // The labels stage has run: auto and project are its folder.
  const cv::Mat road(street.image_size(), CV_8UC1, cv::Scalar(0));
  WriteImage(LabelIndexPath(layout.LabelsDir(), FrameStem(0)), road);
  for (const char* spec : {"auto", "project"}) {
    const FrameLabelSource source = ResolveLabelSource(spec, project, street);
    EXPECT_FALSE(source.ground_truth) << spec;
    EXPECT_EQ(source.dir, layout.LabelsDir()) << spec;
  }
  EXPECT_TRUE(ResolveLabelSource("gt", project, street).ground_truth);
  EXPECT_EQ(LabelImageFolder("labels", project, &street), LabelIndexDir(layout.LabelsDir()));

  // Hand labels: only the frames someone labelled are available.
  WriteImage(layout.AnnotationLabels(FrameStem(2)), road);
  const FrameLabelSource hand = ResolveLabelSource("annotations", project, street);
  EXPECT_TRUE(hand.annotations);
  EXPECT_EQ(hand.dir, layout.AnnotationLabelsDir());
  EXPECT_EQ(hand.Available({0, 1, 2}), std::vector<int>{2});
  EXPECT_EQ(hand.Describe(), "hand labels " + layout.AnnotationLabelsDir().string());
  EXPECT_EQ(LabelImageFolder("annotations", project, &street), layout.AnnotationLabelsDir());
  EXPECT_EQ(LabelImageFolder("gt", project, &street),
            street.frames().front().gt_labels->parent_path());

  // Any other spelling is a labels folder of its own.
  const fs::path elsewhere = Dir() / "elsewhere";
  WriteImage(LabelIndexPath(elsewhere, FrameStem(1)), road);
  EXPECT_EQ(ResolveLabelSource(elsewhere.string(), project, street).dir, elsewhere);
  const std::string missing =
      testing::ErrorOf([&] { ResolveLabelSource((Dir() / "nowhere").string(), project, street); });
  EXPECT_NE(missing.find("nowhere"), std::string::npos) << missing;
  EXPECT_NE(testing::ErrorOf([&] {
              LabelImageFolder("recursive", project, &street);
            }).find("is not a folder of label images"),
            std::string::npos);
}

TEST(ResolveLabelSource, ADatasetWithoutGroundTruthSaysWhatToDo) {
  testing::ScratchDir dir;
  const Dataset plain = Dataset::Open(testing::WriteTinySequence(dir / "plain", 2));
  const fs::path project = dir / "project";
  EXPECT_NE(testing::ErrorOf([&] {
              ResolveLabelSource("gt", project, plain);
            }).find("has no ground-truth labels for --labels gt"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] {
              ResolveLabelSource("auto", project, plain);
            }).find("holds no labels; label the frames first"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] {
              LabelImageFolder("gt", project, &plain);
            }).find("has no ground-truth labels"),
            std::string::npos);
}

}  // namespace
}  // namespace semap
