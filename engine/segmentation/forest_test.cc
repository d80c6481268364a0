#include "segmentation/forest.h"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <random>

#include "core/error.h"
#include "testing.h"

namespace semap {
namespace {

// Samples of three classes on one image with a 2-channel context grid: class 0 where point
// channel 0 < 0.3, else class 1 or 2 by whether context channel 1 is high two cells to the
// right. Both test kinds are needed to separate them.
TrainingSamples SeparableProblem(int n, uint32_t seed) {
  TrainingSamples d;
  d.num_classes = 3;
  d.point_channels = 2;
  d.context_channels = 2;
  ContextIntegrals ctx;
  ctx.cell_px = 1;
  ctx.grid_w = 64;
  ctx.grid_h = 64;
  ctx.channels = 2;
  ctx.sums.assign(2 * 65 * 65, 0.0F);
  std::vector<float> cells(64 * 64);
  std::mt19937 rng(7);
  for (float& c : cells) c = std::bernoulli_distribution(0.5)(rng) ? 1.0F : 0.0F;
  for (int gy = 0; gy < 64; ++gy) {
    float row = 0;
    for (int gx = 0; gx < 64; ++gx) {
      row += cells[gy * 64 + gx];
      ctx.sums[65 * 65 + (gy + 1) * 65 + gx + 1] = ctx.sums[65 * 65 + gy * 65 + gx + 1] + row;
    }
  }
  d.images.push_back(ctx);
  std::mt19937 r(seed);
  std::uniform_real_distribution<float> u(0, 1);
  std::uniform_int_distribution<int> cell(0, 61);
  for (int i = 0; i < n; ++i) {
    TrainingSamples::Sample s;
    s.cell_x = static_cast<int16_t>(cell(r));
    s.cell_y = static_cast<int16_t>(cell(r));
    const float p0 = u(r), p1 = u(r);
    const bool high = cells[s.cell_y * 64 + s.cell_x + 2] > 0.5F;
    s.label = p0 < 0.3F ? 0 : (high ? 1 : 2);
    d.samples.push_back(s);
    d.point.push_back(p0);
    d.point.push_back(p1);
  }
  d.class_weight = {1, 1, 1};
  return d;
}

TEST(Forest, LearnsASeparableProblem) {
  const TrainingSamples train = SeparableProblem(6000, 1);
  ForestOptions o;
  o.num_trees = 4;
  o.max_offset_cells = 3;
  o.max_rect_cells = 2;
  const Forest forest = Forest::Train(train, o, NullProgress());
  const TrainingSamples test = SeparableProblem(3000, 2);
  int correct = 0;
  for (std::size_t i = 0; i < test.samples.size(); ++i) {
    float p[3];
    const auto& s = test.samples[i];
    forest.Predict(test.PointOf(i), train.images[0], s.cell_x, s.cell_y, p);
    EXPECT_NEAR(p[0] + p[1] + p[2], 1.0F, 1e-5);
    correct += (std::max_element(p, p + 3) - p) == s.label;
  }
  // Exactly separable: held-out errors come only from thresholds between training values.
  EXPECT_GT(correct, 0.99 * static_cast<double>(test.samples.size()));
  forest.Validate(2, 2, "test");
}

// A model file's forest whose child pointer goes back up (a cycle: prediction would never
// end) or whose leaves are not probabilities is refused by Validate, naming the source.
TEST(Forest, ValidateRefusesCyclesAndLeavesThatAreNotProbabilities) {
  std::vector<ForestNode> nodes(3);
  nodes[0].child = 1;  // children 1 and 2
  nodes[1].child = ~0;
  nodes[2].child = ~1;
  const std::vector<float> leaves = {0.5F, 0.5F, 1.0F, 0.0F};
  EXPECT_NO_THROW(Forest(2, {0}, nodes, leaves).Validate(2, 2, "m.semapseg"));
  std::vector<ForestNode> cycle = nodes;
  cycle.push_back({});
  cycle[1].child = 0;  // node 1 back to 0 and 1
  cycle[3].child = ~0;
  const std::string error =
      testing::ErrorOf([&] { Forest(2, {0}, cycle, leaves).Validate(2, 2, "m.semapseg"); });
  EXPECT_NE(error.find("m.semapseg: forest node 1 points back to node 0"), std::string::npos)
      << error;
  std::vector<float> nan = leaves;
  nan[2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(testing::ErrorOf([&] {
              Forest(2, {0}, nodes, nan).Validate(2, 2, "m.semapseg");
            }).find("class probability of nan"),
            std::string::npos);
}

TEST(Forest, DeterministicForASeed) {
  const TrainingSamples train = SeparableProblem(2000, 1);
  ForestOptions o;
  o.num_trees = 3;
  const Forest a = Forest::Train(train, o, NullProgress());
  const Forest b = Forest::Train(train, o, NullProgress());
  ASSERT_EQ(a.nodes().size(), b.nodes().size());
  EXPECT_EQ(0,
            std::memcmp(a.nodes().data(), b.nodes().data(), a.nodes().size() * sizeof(ForestNode)));
  EXPECT_EQ(a.leaves(), b.leaves());
}

TEST(Forest, BadOptionsAreErrors) {
  ForestOptions o;
  o.num_trees = 0;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.point_test_fraction = 0.8;
  o.diff_test_fraction = 0.5;
  EXPECT_THROW(o.Check(), Error);
}

}  // namespace
}  // namespace semap
