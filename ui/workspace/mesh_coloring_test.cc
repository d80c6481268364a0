#include "ui/workspace/mesh_coloring.h"

#include <gtest/gtest.h>

#include <cmath>

#include "testing.h"

namespace semap::ui {
namespace {

TriangleMesh TwoFaces() {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, -2, 1}, {1, -4, 1}};  // heights 0, 0, 2, 4
  mesh.faces = {{0, 1, 2}, {1, 3, 2}};
  return mesh;
}

TEST(MeshColoringTest, LabelsColourFacesThroughThePalette) {
  const LabelSet labels = LabelSet::Load("road13");
  TriangleMesh mesh = TwoFaces();
  EXPECT_FALSE(CanColor(mesh, MeshColoring::kLabel));
  mesh.face_labels = {1, 200};  // 200: not a class
  const MeshColors colors = ColorMesh(mesh, MeshColoring::kLabel, labels);
  EXPECT_TRUE(colors.per_face);
  ASSERT_EQ(colors.colors.size(), 2u);
  EXPECT_EQ(colors.colors[0], labels.at(1).color);
  EXPECT_EQ(colors.colors[1], labels.at(labels.void_id()).color);
}

TEST(MeshColoringTest, HeightRampsFromLowToHighVertices) {
  const MeshColors colors = ColorMesh(TwoFaces(), MeshColoring::kHeight, LabelSet::Load("road13"));
  EXPECT_FALSE(colors.per_face);
  EXPECT_EQ(colors.colors[0], TurboColor(0));
  EXPECT_EQ(colors.colors[3], TurboColor(1));
  EXPECT_EQ(colors.colors[2], TurboColor(0.5));
}

TEST(MeshColoringTest, BestColoringFallsBackToWhatTheMeshHas) {
  TriangleMesh mesh = TwoFaces();
  EXPECT_EQ(BestColoring(mesh, MeshColoring::kLabel), MeshColoring::kHeight);
  mesh.vertex_colors.assign(4, Rgb{1, 2, 3});
  EXPECT_EQ(BestColoring(mesh, MeshColoring::kLabel), MeshColoring::kRgb);
  EXPECT_EQ(ColorMesh(mesh, MeshColoring::kRgb, LabelSet::Load("road13")).colors[3],
            (Rgb{1, 2, 3}));
}

TEST(MeshColoringTest, ParsesNamesAndRejectsOthers) {
  for (MeshColoring c : {MeshColoring::kLabel, MeshColoring::kRgb, MeshColoring::kHeight,
                         MeshColoring::kConfidence}) {
    EXPECT_EQ(ParseMeshColoring(MeshColoringName(c)), c);
  }
  EXPECT_NE(semap::testing::ErrorOf([] { ParseMeshColoring("quality"); }).find("quality"),
            std::string::npos);
}

TEST(MeshColoringTest, ConfidenceColoursFacesOnlyWhenEveryFaceHasOne) {
  const TriangleMesh mesh = TwoFaces();
  EXPECT_FALSE(CanColor(mesh, MeshColoring::kConfidence));
  EXPECT_FALSE(CanColor(mesh, MeshColoring::kConfidence, {0.5f}));  // one for two faces
  EXPECT_EQ(BestColoring(mesh, MeshColoring::kConfidence), MeshColoring::kHeight);
  const std::vector<float> confidence = {0.0f, 1.0f};
  ASSERT_TRUE(CanColor(mesh, MeshColoring::kConfidence, confidence));
  const MeshColors colors =
      ColorMesh(mesh, MeshColoring::kConfidence, LabelSet::Load("road13"), confidence);
  EXPECT_TRUE(colors.per_face);
  EXPECT_EQ(colors.colors, (std::vector<Rgb>{ConfidenceColor(0), ConfidenceColor(1)}));
}

// Issue 23 B9: turbo's 1.0 was camvid's "building". The confidence ramp keeps at least 25 (RGB
// distance) from every class colour of every label set, and its 1.0 (most faces: confident)
// at least 100: plasma's measured minimum is 29 (at 0.1, near camvid's car), 121 at 1.0.
TEST(MeshColoringTest, ConfidenceRampStaysClearOfEveryClassColour) {
  for (const char* name : {"road13", "camvid11", "kitti10", "object4"}) {
    const LabelSet labels = LabelSet::Load(name);
    for (int i = 0; i <= 20; ++i) {
      const Rgb c = ConfidenceColor(i / 20.0);
      for (const Label& label : labels.classes()) {
        const double d =
            std::hypot(c[0] - label.color[0], c[1] - label.color[1], c[2] - label.color[2]);
        EXPECT_GE(d, i == 20 ? 100 : 25) << name << " " << label.name << " at " << i / 20.0;
      }
    }
  }
  EXPECT_NE(ConfidenceColor(0), ConfidenceColor(1));
}

}  // namespace
}  // namespace semap::ui
