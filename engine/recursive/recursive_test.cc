#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <utility>

#include "core/checksum.h"
#include "core/error.h"
#include "core/label_set.h"
#include "io/atomic_file.h"
#include "recursive/features.h"
#include "recursive/knn_model.h"
#include "recursive/recursive_labeller.h"
#include "recursive/spanning_tree.h"
#include "segmentation/superpixels.h"
#include "synth/sequence.h"
#include "testing.h"

namespace semap {
namespace {

PinholeCamera TestCamera(int width, int height) {
  return {.fx = 100,
          .fy = 100,
          .cx = width / 2.0,
          .cy = height / 2.0,
          .width = width,
          .height = height};
}

TEST(Features, LayoutAndMissingDepthDefaults) {
  const int w = 64, h = 32;
  cv::Mat image(h, w, CV_8UC3, cv::Scalar(10, 20, 30));  // B, G, R
  image(cv::Rect(32, 0, 32, h)).setTo(cv::Scalar(200, 100, 50));
  Superpixels sp;
  sp.count = 3;
  sp.labels = cv::Mat(h, w, CV_32SC1, cv::Scalar(0));
  sp.labels(cv::Rect(32, 0, 16, h)).setTo(1);
  sp.labels(cv::Rect(48, 0, 16, h)).setTo(2);
  cv::Mat depth(h, w, CV_32FC1, cv::Scalar(0));
  depth(cv::Rect(0, 0, 32, h)).setTo(5.0F);  // superpixel 0: a fronto-parallel plane at 5 m
  depth.at<float>(0, 32) = 8.0F;             // superpixel 1: one point only
  // Superpixel 2 has no depth at all: not a node.
  NodeFeatureOptions options;
  options.stride = 1;
  const FrameNodes nodes = ComputeFrameNodes(image, depth, TestCamera(w, h), sp, options);
  options.min_points = 1;
  const FrameNodes with_single = ComputeFrameNodes(image, depth, TestCamera(w, h), sp, options);
  ASSERT_EQ(nodes.size(), 1);
  EXPECT_EQ(nodes.node_of_superpixel[2], -1);
  ASSERT_EQ(with_single.size(), 2);
  const FeatureVector& f = nodes.features[0];
  EXPECT_EQ(f.size(), 21U);
  EXPECT_NEAR(f[kFeatureRgbMean + 0], 30, 1e-3);  // R
  EXPECT_NEAR(f[kFeatureRgbMean + 2], 10, 1e-3);  // B
  EXPECT_NEAR(f[kFeatureRgbStd], 0, 1e-3);
  EXPECT_NEAR(f[kFeatureRow], (h - 1) / 2.0 / h, 1e-4);
  EXPECT_NEAR(f[kFeatureCentroid], 5.0, 1e-4);  // depth
  // Camera centre row 16, mean row 15.5: height -y = 0.5 / 100 * 5 m.
  EXPECT_NEAR(f[kFeatureCentroid + 1], 0.025, 1e-4);
  EXPECT_NEAR(f[kFeaturePlanarity], 0, 1e-3);  // a perfect plane
  EXPECT_NEAR(f[kFeatureVertical], 0, 1e-3);   // its normal is the optical axis
  // Superpixel 0 lies in front of its only 3D neighbour (1 at 8 m): |5 - 8| = 3, std 0.
  const FeatureVector& g = with_single.features[0];
  EXPECT_NEAR(g[kFeatureInFront], 3.0, 1e-4);
  EXPECT_NEAR(g[kFeatureInFront + 1], 0.0, 1e-4);
  // The one-point superpixel gets the defaults: behind its neighbour, no plane, no normal.
  const FeatureVector& d = with_single.features[1];
  for (int k : {kFeatureInFront, kFeatureInFront + 1, kFeatureNeighbourPlanarity, kFeaturePlanarity,
                kFeatureVertical}) {
    EXPECT_EQ(d[k], 0.0F) << "feature " << k;
  }
  EXPECT_NEAR(d[kFeatureCentroid], 8.0, 1e-4);
  EXPECT_NEAR(d[kFeatureLabMean], 100.0 * 0.5, 50.0);  // a Lab mean in true units
}

TEST(Knn, PosteriorFollowsEquationFour) {
  // Toy counts: 10 neighbours, 6 of class 0, 4 of class 1; class 0 is 9x more frequent.
  const std::vector<int> counts = {6, 4, 0};
  const std::vector<std::int64_t> classes = {900, 100, 0};
  std::vector<float> p(3);
  NormalisedKnnPosterior(counts, classes, 10, p);
  const double r0 = (6.5 / 4.5) * (100.0 / 900.0), r1 = (4.5 / 6.5) * (900.0 / 100.0);
  EXPECT_NEAR(p[0], r0 / (r0 + r1), 1e-6);
  EXPECT_NEAR(p[1], r1 / (r0 + r1), 1e-6);
  EXPECT_EQ(p[2], 0.0F);  // never seen in training
  EXPECT_NEAR(p[0] + p[1] + p[2], 1.0, 1e-6);
  EXPECT_GT(p[1], p[0]);  // the rare class wins despite fewer votes: the point of eq. (4)
  // Balanced classes: the posterior orders like the raw vote.
  NormalisedKnnPosterior(std::vector<int>{7, 3, 0}, std::vector<std::int64_t>{50, 50, 50}, 10, p);
  EXPECT_GT(p[0], p[1]);
  EXPECT_GT(p[1], p[2]);
}

// A four-class model of n samples; draw(i, rng) gives sample i's features and label.
template <class Draw>
RecursiveModel MakeModel(int n, unsigned seed, Draw draw) {
  RecursiveModel m;
  m.num_labels = 4;
  m.class_counts.assign(4, 0);
  std::mt19937 rng(seed);
  for (int i = 0; i < n; ++i) {
    const auto [f, label] = draw(i, rng);
    m.samples.push_back(f);
    m.labels.push_back(static_cast<std::uint8_t>(label));
    ++m.class_counts[label];
  }
  return m;
}

RecursiveModel ToyModel() {
  // Two well-separated clusters in the Lab mean; everything else equal.
  return MakeModel(200, 3, [](int i, std::mt19937& rng) {
    std::normal_distribution<float> noise(0, 1);
    FeatureVector f{};
    const int label = i % 2 == 0 ? 0 : 3;
    for (float& v : f) v = noise(rng);
    f[kFeatureLabMean] += label == 0 ? -10 : 10;
    return std::pair{f, label};
  });
}

TEST(Knn, ClassifiesClustersAndRespectsFeatureSet) {
  RecursiveModel m = ToyModel();
  FeatureVector q{};
  q[kFeatureLabMean] = 9;
  std::vector<float> p(4);
  KnnClassifier(m).Posterior(q, p);
  EXPECT_GT(p[3], 0.9);
  // 3D-only features cannot see the Lab cluster: the vote is near chance.
  m.feature_set = FeatureSet::k3d;
  KnnClassifier(m).Posterior(q, p);
  EXPECT_LT(p[3], 0.9);
  EXPECT_GT(p[3], 0.05);
}

// Squared distances of `q` to every sample in the classifier's normalised space (all 21
// dimensions, zero mean and unit variance per dimension over the samples), ascending.
std::vector<float> BruteForceSquaredDistances(const RecursiveModel& m, const FeatureVector& q) {
  std::vector<double> mean(kFeatureDims, 0), sd(kFeatureDims, 0);
  for (const FeatureVector& f : m.samples) {
    for (int d = 0; d < kFeatureDims; ++d) mean[d] += f[d] / double(m.samples.size());
  }
  for (const FeatureVector& f : m.samples) {
    for (int d = 0; d < kFeatureDims; ++d) {
      sd[d] += (f[d] - mean[d]) * (f[d] - mean[d]) / double(m.samples.size());
    }
  }
  std::vector<float> out;
  for (const FeatureVector& f : m.samples) {
    double sum = 0;
    for (int d = 0; d < kFeatureDims; ++d) sum += std::pow((f[d] - q[d]) / std::sqrt(sd[d]), 2);
    out.push_back(static_cast<float>(sum));
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Knn, ExactSearchMatchesBruteForceAndApproximationKeepsItsBound) {
  // Unit-free scales per dimension (1-4), so that the normalisation matters.
  auto random_feature = [](std::mt19937& rng) {
    std::normal_distribution<float> noise(0, 1);
    FeatureVector f{};
    for (int d = 0; d < kFeatureDims; ++d) f[d] = noise(rng) * static_cast<float>(1 + d % 4);
    return f;
  };
  RecursiveModel m = MakeModel(3000, 5, [&](int i, std::mt19937& rng) {
    return std::pair{random_feature(rng), i % 4};
  });
  m.k = 10;
  std::mt19937 rng(6);
  const KnnClassifier exact(m, 0.0F), approximate(m, 4.0F);
  std::uint32_t ids[10];
  float exact_d[10], approx_d[10];
  int differing = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const FeatureVector q = random_feature(rng);
    const std::vector<float> truth = BruteForceSquaredDistances(m, q);
    ASSERT_EQ(exact.Neighbours(q, ids, exact_d), 10);
    ASSERT_EQ(approximate.Neighbours(q, ids, approx_d), 10);
    for (int i = 0; i < 10; ++i) {
      // float against double normalisation: relative 1e-4.
      EXPECT_NEAR(exact_d[i], truth[i], 1e-4 * truth[i]) << "trial " << trial << " rank " << i;
      EXPECT_GE(approx_d[i], truth[i] * (1 - 1e-4F));
      EXPECT_LE(approx_d[i], 5.0F * truth[i] * (1 + 1e-4F));
      differing += approx_d[i] > exact_d[i] * (1 + 1e-4F) ? 1 : 0;
    }
  }
  // The approximate search does skip true neighbours (else it bought nothing): 150 of the 500
  // ranks differ, deterministic for this seed; the bound leaves room for another compiler's
  // rounding in the tree's split values.
  EXPECT_GE(differing, 50) << differing;
  EXPECT_THROW(KnnClassifier(m, -1.0F), Error);
  EXPECT_THROW(KnnClassifier(m, std::nanf("")), Error);
}

TEST(Mst, MatchesBruteForcePrimOnRandomPoints) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-5, 5);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<Eigen::Vector3f> p(40 + trial * 10);
    for (auto& x : p) x = {u(rng), u(rng), u(rng)};
    const std::vector<TreeEdge> tree = EuclideanMst(p);
    ASSERT_EQ(tree.size(), p.size() - 1);
    // Spanning: union-find joins every point.
    std::vector<int> root(p.size());
    std::iota(root.begin(), root.end(), 0);
    auto find = [&](int i) {
      while (root[i] != i) i = root[i] = root[root[i]];
      return i;
    };
    double weight = 0;
    for (const TreeEdge& e : tree) {
      ASSERT_NE(find(e.i), find(e.j)) << "cycle";
      root[find(e.i)] = find(e.j);
      EXPECT_NEAR(e.length, (p[e.i] - p[e.j]).norm(), 1e-5);
      weight += e.length;
    }
    // Kruskal over all pairs as the reference minimum weight.
    std::vector<TreeEdge> all;
    for (int i = 0; i < static_cast<int>(p.size()); ++i) {
      for (int j = i + 1; j < static_cast<int>(p.size()); ++j) {
        all.push_back({i, j, (p[i] - p[j]).norm()});
      }
    }
    std::sort(all.begin(), all.end(),
              [](const TreeEdge& a, const TreeEdge& b) { return a.length < b.length; });
    std::iota(root.begin(), root.end(), 0);
    double reference = 0;
    for (const TreeEdge& e : all) {
      if (find(e.i) == find(e.j)) continue;
      root[find(e.i)] = find(e.j);
      reference += e.length;
    }
    EXPECT_NEAR(weight, reference, 1e-4 * reference);
  }
  EXPECT_TRUE(EuclideanMst(std::vector<Eigen::Vector3f>(1)).empty());
}

TEST(Model, FileRoundTripAndErrors) {
  testing::ScratchDir dir;
  RecursiveModel m = ToyModel();
  m.pairwise.colour_weight = 0.5F;
  m.feature_set = FeatureSet::kImage;
  m.Save(dir / "m.srk");
  const RecursiveModel r = RecursiveModel::Load(dir / "m.srk");
  EXPECT_EQ(r.label_set, "object4");
  EXPECT_EQ(r.feature_set, FeatureSet::kImage);
  EXPECT_EQ(r.pairwise.colour_weight, 0.5F);
  EXPECT_EQ(r.class_counts, m.class_counts);
  EXPECT_EQ(r.labels, m.labels);
  ASSERT_EQ(r.samples.size(), m.samples.size());
  EXPECT_EQ(r.samples[17], m.samples[17]);
  r.Save(dir / "again.srk");
  EXPECT_EQ(ReadFileBytes(dir / "m.srk"), ReadFileBytes(dir / "again.srk"));

  const std::string bytes = ReadFileBytes(dir / "m.srk");
  auto write = [&](const std::string& name, const std::string& content) {
    std::ofstream(dir / name, std::ios::binary) << content;
    return dir / name;
  };
  auto message = [](const std::filesystem::path& path) {
    try {
      RecursiveModel::Load(path);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(write("cut.srk", bytes.substr(0, bytes.size() - 7))).find("truncated"),
            std::string::npos);
  std::string other = bytes;
  other[8] = 9;  // version field right after the 8-byte magic
  EXPECT_NE(message(write("v9.srk", other)).find("version 9"), std::string::npos);
  EXPECT_NE(message(write("bad.srk", "hello world, not a model")).find("bad magic"),
            std::string::npos);
  EXPECT_NE(message(dir / "absent.srk"), "no error");

  // Hostile edits, re-checksummed where the point is that the reader checks more than the sum.
  const auto resummed = [](std::string b) {
    const std::uint64_t sum = Fnv1a(std::string_view(b).substr(0, b.size() - 8));
    std::memcpy(b.data() + b.size() - 8, &sum, 8);
    return b;
  };
  const std::size_t n = m.samples.size();
  const std::size_t count_at = bytes.size() - 8 - n * (sizeof(FeatureVector) + 1) - 8;
  std::string flipped = bytes;
  flipped[count_at + 8 + 5] ^= 0x40;  // inside the first sample's features
  EXPECT_NE(message(write("flip.srk", flipped)).find("checksum mismatch"), std::string::npos);
  std::string huge = bytes;
  const std::uint64_t claim = 1ULL << 32;  // used to be allocated before reading: bad_alloc
  std::memcpy(huge.data() + count_at, &claim, 8);
  EXPECT_NE(message(write("huge.srk", resummed(huge))).find("4294967296 samples claimed"),
            std::string::npos);
  std::string nan = bytes;
  const float not_a_number = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan.data() + count_at + 8, &not_a_number, 4);
  EXPECT_NE(message(write("nan.srk", resummed(nan))).find("not finite"), std::string::npos);
  std::string unknown = bytes;
  unknown.replace(unknown.find("object4"), 7, "nopeset");
  EXPECT_NE(message(write("nope.srk", resummed(unknown))).find("nope.srk: names the label set"),
            std::string::npos);
}

}  // namespace
}  // namespace semap
