// The ground map on synthetic flat worlds whose labels are known everywhere: the homography,
// the online vote, the CRF and the tiling, plus the whole-dataset driver on a small synthetic
// street and its bad-input errors.

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "core/error.h"
#include "core/label_set.h"
#include "groundmap/ground_map.h"
#include "groundmap/ground_plane.h"
#include "groundmap/groundmap_sequence.h"
#include "io/dataset.h"
#include "small_street.h"
#include "synth/sequence.h"
#include "testing.h"

namespace semap {
namespace {

using testing::ErrorOf;
using testing::ScratchDir;

PinholeCamera SmallCamera() {
  return {.fx = 180, .fy = 180, .cx = 159.5, .cy = 40, .width = 320, .height = 120};
}

// Camera `forward_m` along a heading of `yaw` radians (about world y), level, at x0.
Pose CameraAt(double x0, double forward_m, double yaw) {
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitY()).toRotationMatrix();
  pose.translation() = Vec3(x0, -1.65, 0) + pose.linear() * Vec3(0, 0, forward_m);
  return pose;
}

const LabelSet& Road13() {
  static const LabelSet labels = LabelSet::Load("road13");
  return labels;
}

// The true ground of the flat test world: road within 3.5 m of x = 100, pavement to 6.5 m,
// verge beyond; `salt` replaces a hashed 6 % of the 10 cm cells by vehicle (isolated errors).
uint8_t TrueLabel(double x, double z, bool salt) {
  if (salt) {
    const auto cx = static_cast<std::int64_t>(std::floor(x * 10));
    const auto cz = static_cast<std::int64_t>(std::floor(z * 10));
    const std::uint64_t h = (static_cast<std::uint64_t>(cx) * 73856093ULL) ^
                            (static_cast<std::uint64_t>(cz) * 19349663ULL);
    if ((h * 2654435761ULL >> 16) % 100 < 6) return 2;
  }
  const double d = std::abs(x - 100);
  return d < 3.5 ? 0 : d < 6.5 ? 4 : 6;
}

// Renders the flat world's labels as the camera sees them (sky above the horizon).
cv::Mat RenderGround(const PinholeCamera& camera, const Pose& world_from_cam, bool salt) {
  const GroundHomography h(camera, world_from_cam, GroundPlane::Level(1.65));
  cv::Mat labels(camera.height, camera.width, CV_8UC1, cv::Scalar(7));
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const std::optional<Eigen::Vector2d> g = h.PixelToGround(u, v);
      if (g) labels.at<uint8_t>(v, u) = TrueLabel(g->x(), g->y(), salt);
    }
  }
  return labels;
}

TEST(GroundHomography, CellPixelRoundTrip) {
  const PinholeCamera camera = SmallCamera();
  Pose pose = CameraAt(12, 30, 0.6);
  pose.linear() = pose.linear() * Eigen::AngleAxisd(0.05, Vec3::UnitX()).toRotationMatrix();
  const GroundPlane tilted{Vec3(0.03, 1, -0.04).normalized(), 1.5};
  for (const GroundPlane& plane : {GroundPlane::Level(1.65), tilted}) {
    const GroundHomography h(camera, pose, plane);
    EXPECT_LT((h.forward() * h.inverse() - Mat3::Identity()).norm(), 1e-9);
    int checked = 0;
    for (int v = 0; v < camera.height; v += 7) {
      for (int u = 0; u < camera.width; u += 11) {
        const std::optional<Eigen::Vector2d> g = h.PixelToGround(u, v);
        if (!g) continue;
        const std::optional<Eigen::Vector2d> p = h.GroundToPixel(g->x(), g->y());
        ASSERT_TRUE(p);
        // Round trip through metres of world coordinates: double precision, far below a pixel.
        EXPECT_NEAR(p->x(), u, 1e-6);
        EXPECT_NEAR(p->y(), v, 1e-6);
        // The inverse homography gives the same ground point as the ray-plane intersection.
        const Vec3 q = h.inverse() * Vec3(u, v, 1);
        EXPECT_NEAR(q.x() / q.z(), g->x(), 1e-6);
        EXPECT_NEAR(q.y() / q.z(), g->y(), 1e-6);
        // The point lies on the plane in the camera frame.
        const Vec3 c = *h.PixelToCamera(u, v);
        EXPECT_NEAR(plane.normal.dot(c), plane.height, 1e-9);
        ++checked;
      }
    }
    EXPECT_GT(checked, 150);
    EXPECT_FALSE(h.PixelToGround(160, 0));  // above the horizon (cy = 40, level camera)
  }
}

// The published flat-world vote: these worlds are flat, so it is exact on them.
GroundMapOptions TestOptions() {
  GroundMapOptions o;
  o.vote = GroundMapOptions::Vote::kHomography;
  o.tile_cells = 64;
  o.crf_margin_cells = 16;
  o.patch_far_m = 20;
  o.patch_half_width_m = 10;
  return o;
}

// Drives `frames` metres up the road, 1 m per frame.
void Drive(GroundMap& map, int frames, bool salt) {
  const PinholeCamera camera = SmallCamera();
  for (int i = 0; i < frames; ++i) {
    const Pose pose = CameraAt(100, i, 0);
    map.AddFrame(RenderGround(camera, pose, salt), camera, pose, GroundPlane::Level(1.65));
  }
}

TEST(GroundMap, FlatLabelledGroundGivesTheRightMap) {
  ScratchDir dir;
  GroundMapOptions options = TestOptions();
  options.run_crf = false;
  GroundMap map(Road13(), options, dir / "tiles");
  Drive(map, 20, false);
  const GroundMapSolution solution = map.Solve();
  std::int64_t interior = 0, wrong_interior = 0, observed = 0, wrong = 0;
  for (const auto& [key, tile] : solution.tiles) {
    for (int z = 0; z < options.tile_cells; ++z) {
      for (int x = 0; x < options.tile_cells; ++x) {
        const uint8_t label = tile.crf[x + z * options.tile_cells];
        if (label == GroundMapSolution::kUnobserved) continue;
        EXPECT_NE(label, 7) << "sky entered the map";
        const double wx = (key.x * options.tile_cells + x + 0.5) * 0.1;
        const double wz = (key.z * options.tile_cells + z + 0.5) * 0.1;
        const bool ok = label == TrueLabel(wx, wz, false);
        ++observed;
        wrong += !ok;
        // Cells not cut by a class boundary (at |x - 100| = 3.5 and 6.5 m) hold only pixels of
        // their own class, so their vote is exact.
        const double d = std::abs(wx - 100);
        if (std::abs(d - 3.5) > 0.1 && std::abs(d - 6.5) > 0.1) {
          ++interior;
          wrong_interior += !ok;
        }
      }
    }
  }
  EXPECT_EQ(wrong_interior, 0) << "of " << interior;
  // Boundary cells are split between two classes and the larger share wins; measured: 0 wrong.
  EXPECT_LT(static_cast<double>(wrong) / observed, 0.001);
}

// A car (a box 2 m wide, 4 m long, 1.5 m high, its body `clearance` above the road) on the flat
// road, `near` metres ahead and 1 to 3 m to the right of a level camera: its labels and exact
// depth (metres along the optical axis) as the camera sees them, the road (0) everywhere else
// below the horizon.
void RenderCar(const PinholeCamera& camera, cv::Mat& labels, cv::Mat& depth, double near = 10,
               double clearance = 0) {
  labels = cv::Mat(camera.height, camera.width, CV_8UC1, cv::Scalar(7));
  depth = cv::Mat(camera.height, camera.width, CV_32FC1, cv::Scalar(0));
  const Eigen::Array3d lo(1, 0.15 - clearance, near), hi(3, 1.65 - clearance, near + 4);
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Array3d ray((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1);
      // Slab test: the ray's z at entry into the box.
      const Eigen::Array3d a = lo / ray, b = hi / ray;
      const double enter = a.min(b).maxCoeff(), leave = a.max(b).minCoeff();
      if (enter <= leave && enter > 0) {
        labels.at<uint8_t>(v, u) = 2;
        depth.at<float>(v, u) = static_cast<float>(enter);
      } else if (ray.y() > 0) {
        labels.at<uint8_t>(v, u) = 0;
        depth.at<float>(v, u) = static_cast<float>(1.65 / ray.y());
      }
    }
  }
}

// Issue 26: the flat-world vote sends the car's side onto the road behind it, a streak that
// grows with distance; the depth vote puts it on its footprint, and the road it hides gets no
// vote from this frame.
TEST(GroundMap, TheDepthVotePutsACarOnItsFootprintNotBehindIt) {
  ScratchDir dir;
  const PinholeCamera camera = SmallCamera();
  cv::Mat labels, depth;
  RenderCar(camera, labels, depth);
  Pose pose = Pose::Identity();
  pose.translation() = Vec3(0, -1.65, 0);
  const auto vehicle_cells = [&](GroundMapOptions::Vote vote, double z0, double z1) {
    GroundMapOptions options = TestOptions();
    options.vote = vote;
    options.run_crf = false;
    GroundMap map(Road13(), options, dir / ("tiles" + std::to_string(static_cast<int>(vote))));
    map.AddFrame(labels, camera, pose, GroundPlane::Level(1.65), depth);
    const GroundMapSolution solution = map.Solve();
    int n = 0;
    for (std::int64_t cz = static_cast<std::int64_t>(z0 * 10); cz < z1 * 10; ++cz) {
      for (std::int64_t cx = 0; cx < 40; ++cx) n += solution.Label(cx, cz) == 2;
    }
    return n;
  };
  using Vote = GroundMapOptions::Vote;
  // Behind the car, 14-20 m: the flat-world streak, and nothing from the depth vote.
  EXPECT_GT(vehicle_cells(Vote::kHomography, 14, 20), 100);  // measured: 192
  EXPECT_EQ(vehicle_cells(Vote::kDepth, 14, 20), 0);
  // Its footprint (x 1-3 m, z 10-14 m): its rear face is a row of 20 cells at z = 10 m; its
  // left side, seen edge-on from x = 0 by a few pixel columns, adds a few cells up to the
  // depth vote's 12 m. Measured: 24 (23 with no footprint offset).
  const int footprint = vehicle_cells(Vote::kDepth, 10, 14);
  EXPECT_GE(footprint, 18);
  EXPECT_LE(footprint, 40);
}

// One vehicle pixel 2.2 m above the road votes at the cell of its own column, moved the
// footprint offset away from the camera, with the distance weight of its footprint on the plane
// (the point straight below it), not of the point itself.
TEST(GroundMap, AnObjectPointVotesInItsColumnWithItsFootprintsWeight) {
  ScratchDir dir;
  const PinholeCamera camera = SmallCamera();
  cv::Mat labels(camera.height, camera.width, CV_8UC1, cv::Scalar(7));  // sky: no vote
  cv::Mat depth(camera.height, camera.width, CV_32FC1, cv::Scalar(0));
  const int u = 200, v = 30;
  const double d = 10;
  labels.at<uint8_t>(v, u) = 2;
  depth.at<float>(v, u) = static_cast<float>(d);
  GroundMapOptions options = TestOptions();
  options.vote = GroundMapOptions::Vote::kDepth;
  options.weighting = GroundMapOptions::Weighting::kDistance;
  options.run_crf = false;
  GroundMap map(Road13(), options, dir / "tiles");
  Pose pose = Pose::Identity();
  pose.translation() = Vec3(0, -1.65, 0);
  const FrameVotes votes = map.AddFrame(labels, camera, pose, GroundPlane::Level(1.65), depth);
  EXPECT_EQ(votes.pixels, 1);
  EXPECT_EQ(votes.footprints, 1);
  const Vec3 p((u - camera.cx) / camera.fx * d, (v - camera.cy) / camera.fy * d, d);
  const Vec3 foot(p.x(), 1.65, p.z());  // 1.65 - p.y() = 2.2 m below the point
  const double weight =
      1.0 / (1.0 + foot.squaredNorm() / (options.weight_distance_m * options.weight_distance_m));
  const Vec3 at = p + options.footprint_offset_m * Vec3(p.x(), 0, p.z()).normalized();
  const auto cx = static_cast<std::int64_t>(std::floor(at.x() / options.cell_m));
  const auto cz = static_cast<std::int64_t>(std::floor(at.z() / options.cell_m));
  const std::vector<float> cell = map.CellVotes(cx, cz);
  const auto& classes = map.map_classes();
  const size_t vehicle = std::find(classes.begin(), classes.end(), 2) - classes.begin();
  ASSERT_LT(vehicle, classes.size());
  EXPECT_NEAR(cell[vehicle], weight, 1e-6);
  EXPECT_NEAR(cell.back(), weight, 1e-6);
  EXPECT_EQ(map.CellVotes(cx, cz + 1).back(), 0.0F);
}

// Stereo puts a car's rear face (at z = 10 m) up to a few centimetres nearer or farther; the
// footprint offset moves what is seen of the car into its footprint (z 10-14 m) rather than onto
// the road before it, and no deeper than the offset.
TEST(GroundMap, TheFootprintOffsetPutsTheSeenFaceInsideTheFootprint) {
  ScratchDir dir;
  const PinholeCamera camera = SmallCamera();
  cv::Mat labels, depth;
  RenderCar(camera, labels, depth);
  depth.setTo(9.97, labels == 2);  // 3 cm too near (a rear face seen square-on: one depth)
  Pose pose = Pose::Identity();
  pose.translation() = Vec3(0, -1.65, 0);
  const auto vehicle_rows = [&](double offset) {
    GroundMapOptions options = TestOptions();
    options.vote = GroundMapOptions::Vote::kDepth;
    options.run_crf = false;
    options.footprint_offset_m = offset;
    GroundMap map(Road13(), options, dir / ("tiles" + std::to_string(offset)));
    map.AddFrame(labels, camera, pose, GroundPlane::Level(1.65), depth);
    const GroundMapSolution solution = map.Solve();
    std::set<std::int64_t> rows;  // cz of the cells mapped as vehicle
    for (std::int64_t cz = 80; cz < 140; ++cz) {
      for (std::int64_t cx = 0; cx < 40; ++cx) {
        if (solution.Label(cx, cz) == 2) rows.insert(cz);
      }
    }
    return rows;
  };
  const std::set<std::int64_t> at_point = vehicle_rows(0);
  ASSERT_FALSE(at_point.empty());
  EXPECT_EQ(*at_point.begin(), 99);  // z 9.9-10 m: in front of the car
  const std::set<std::int64_t> offset = vehicle_rows(0.2);
  ASSERT_FALSE(offset.empty());
  EXPECT_EQ(*offset.begin(), 101);  // 9.97 m + 0.2 m along slightly oblique rays: 10.1-10.2 m
  EXPECT_LE(*offset.rbegin(), 101);
}

// The road seen under a car's body is, from above, the car: with the overhang rule it does not
// vote. A body 0.3 m up seen from 6 m shows the road under it from 6 to 7.3 m; a van's, 0.45 m up
// seen from 9 m, from 9 m to the depth vote's range (12 m), beyond a 2 m bound.
TEST(GroundMap, RoadSeenUnderACarDoesNotVote) {
  ScratchDir dir;
  const PinholeCamera camera = SmallCamera();
  Pose pose = Pose::Identity();
  pose.translation() = Vec3(0, -1.65, 0);
  const auto road_cells_under_car = [&](double near, double clearance, double overhang) {
    cv::Mat labels, depth;
    RenderCar(camera, labels, depth, near, clearance);
    GroundMapOptions options = TestOptions();
    options.vote = GroundMapOptions::Vote::kDepth;
    options.run_crf = false;
    if (overhang >= 0) options.overhang_m = overhang;
    GroundMap map(Road13(), options,
                  dir / ("tiles" + std::to_string(near) + "_" + std::to_string(overhang)));
    map.AddFrame(labels, camera, pose, GroundPlane::Level(1.65), depth);
    const GroundMapSolution solution = map.Solve();
    int n = 0;
    // Inside the footprint, clear of its rim (x 1.2-2.8 m, from 0.2 m past its rear to 4 m).
    const auto z0 = static_cast<std::int64_t>(std::lround(10 * near)) + 2;
    for (std::int64_t cz = z0; cz < z0 + 38; ++cz) {
      for (std::int64_t cx = 12; cx < 28; ++cx) n += solution.Label(cx, cz) == 0;
    }
    return n;
  };
  EXPECT_GT(road_cells_under_car(6, 0.3, 0), 80);  // measured: 117
  EXPECT_EQ(road_cells_under_car(6, 0.3, 2), 0);
  EXPECT_GT(road_cells_under_car(9, 0.45, 2), 25);  // measured: 48 (11-12 m)
  EXPECT_EQ(road_cells_under_car(9, 0.45, -1), 0);  // the default
}

TEST(GroundMap, OnlineVotesEqualBatchAndSurviveEviction) {
  ScratchDir dir;
  GroundMapOptions resident = TestOptions();
  resident.keep_radius_m = 1e6;
  GroundMapOptions evicting = TestOptions();
  evicting.keep_radius_m = 1;  // every tile the camera is not over is written out and re-read
  GroundMap a(Road13(), resident, dir / "a");
  GroundMap b(Road13(), evicting, dir / "b");
  const PinholeCamera camera = SmallCamera();
  // Batch: every pixel of every frame mapped to its cell independently, through the homography.
  std::map<std::pair<std::int64_t, std::int64_t>, std::array<float, 13>> batch;
  std::int64_t pixels = 0;
  for (int i = 0; i < 12; ++i) {
    const Pose pose = CameraAt(100, 2.5 * i, 0.02 * i);
    const cv::Mat labels = RenderGround(camera, pose, true);
    const GroundHomography h(camera, pose, GroundPlane::Level(1.65));
    for (int v = 0; v < camera.height; ++v) {
      for (int u = 0; u < camera.width; ++u) {
        const std::optional<Vec3> p = h.PixelToCamera(u, v);
        if (!p || p->z() > resident.patch_far_m || std::abs(p->x()) > 10) continue;
        const Vec3 w = pose * *p;
        auto& cell = batch[{static_cast<std::int64_t>(std::floor(w.x() * 10)),
                            static_cast<std::int64_t>(std::floor(w.z() * 10))}];
        const int label = labels.at<uint8_t>(v, u);
        cell[label > 7 ? label - 1 : label] += 1;
        cell[12] += 1;
      }
    }
    const FrameVotes va = a.AddFrame(labels, camera, pose, GroundPlane::Level(1.65));
    const FrameVotes vb = b.AddFrame(labels, camera, pose, GroundPlane::Level(1.65));
    EXPECT_EQ(va.pixels, vb.pixels);
    pixels += va.pixels;
  }
  EXPECT_GT(b.stats().tiles_written, 3);
  // A frame's 20 x 20 m patch covers up to 5 x 5 tiles of 6.4 m; the rest of the 12 frames'
  // tiles were written out.
  EXPECT_LE(b.stats().peak_resident_tiles, 25);
  EXPECT_LT(b.stats().peak_resident_tiles, a.stats().peak_resident_tiles);
  std::int64_t mismatched = 0, total = 0;
  for (const auto& [cell, votes] : batch) {
    const std::vector<float> va = a.CellVotes(cell.first, cell.second);
    const std::vector<float> vb = b.CellVotes(cell.first, cell.second);
    EXPECT_EQ(va, vb);  // the tile files store the votes losslessly
    total += static_cast<std::int64_t>(votes[12]);
    mismatched += va != std::vector<float>(votes.begin(), votes.end());
  }
  EXPECT_EQ(total, pixels);
  // The map and the batch use the same arithmetic; no cell differs.
  EXPECT_EQ(mismatched, 0);
}

TEST(GroundMap, CrfLowersTheEnergyAndCleansSaltNoise) {
  ScratchDir dir;
  GroundMapOptions options = TestOptions();
  options.gamma = 2.0;
  GroundMap map(Road13(), options, dir / "tiles");
  Drive(map, 20, true);
  const GroundMapSolution solution = map.Solve();
  EXPECT_LT(solution.energy_after, solution.energy_before);
  std::int64_t observed = 0, salt_before = 0, salt_after = 0, wrong_after = 0;
  for (const auto& [key, tile] : solution.tiles) {
    for (int i = 0; i < options.tile_cells * options.tile_cells; ++i) {
      if (tile.crf[i] == GroundMapSolution::kUnobserved) continue;
      const double wx = (key.x * options.tile_cells + i % options.tile_cells + 0.5) * 0.1;
      const double wz = (key.z * options.tile_cells + i / options.tile_cells + 0.5) * 0.1;
      ++observed;
      salt_before += tile.unary[i] == 2;
      salt_after += tile.crf[i] == 2;
      wrong_after += tile.crf[i] != TrueLabel(wx, wz, false);
    }
  }
  // About 6 % of the cells are salt in the vote; isolated cells lose against 8 neighbours.
  // Measured: 3209 salt cells of 52098 before, none after, 14 wrong cells at class boundaries.
  EXPECT_LT(salt_after, salt_before / 100);
  EXPECT_LT(static_cast<double>(wrong_after) / observed, 0.002);
}

TEST(GroundMap, TileBordersAreSeamless) {
  ScratchDir dir;
  GroundMapOptions small = TestOptions();  // 6.4 m tiles with a 1.6 m margin
  small.gamma = 2.0;
  GroundMapOptions big = small;
  big.tile_cells = 2048;  // the whole drive (x 88-112 m, z 0-40 m) in tile (0, 0)
  GroundMap a(Road13(), small, dir / "a");
  GroundMap b(Road13(), big, dir / "b");
  Drive(a, 20, true);
  Drive(b, 20, true);
  const GroundMapSolution sa = a.Solve();
  const GroundMapSolution sb = b.Solve();
  ASSERT_EQ(sb.tiles.size(), 1U);
  EXPECT_GT(sa.tiles.size(), 20U);
  std::int64_t cells = 0, differ = 0, differ_near_border = 0;
  for (std::int64_t cz = -10; cz < 420; ++cz) {
    for (std::int64_t cx = 860; cx < 1140; ++cx) {
      const uint8_t la = sa.Label(cx, cz), lb = sb.Label(cx, cz);
      ASSERT_EQ(la == GroundMapSolution::kUnobserved, lb == GroundMapSolution::kUnobserved);
      if (la == GroundMapSolution::kUnobserved) continue;
      ++cells;
      differ += la != lb;
      const bool border = cx % 64 < 2 || cx % 64 > 61 || cz % 64 < 2 || cz % 64 > 61;
      differ_near_border += border && la != lb;
    }
  }
  // Alpha-expansion is a local minimum of each subproblem, so a few cells may differ anywhere;
  // measured: none. Tolerance 0.1 % overall, and no excess at the borders.
  EXPECT_LE(differ, cells / 1000);
  EXPECT_LE(differ_near_border, cells / 5000);

  // Without the margin the border cells lose their outside neighbours and the seams show.
  GroundMapOptions no_margin = small;
  no_margin.crf_margin_cells = 0;
  GroundMap c(Road13(), no_margin, dir / "c");
  Drive(c, 20, true);
  const GroundMapSolution sc = c.Solve();
  std::int64_t differ_without_margin = 0;
  for (std::int64_t cz = -10; cz < 420; ++cz) {
    for (std::int64_t cx = 860; cx < 1140; ++cx)
      differ_without_margin += sc.Label(cx, cz) != sb.Label(cx, cz);
  }
  EXPECT_GT(differ_without_margin, differ);
}

TEST(GroundMap, BadInputErrors) {
  ScratchDir dir;
  GroundMap map(Road13(), TestOptions(), dir / "tiles");
  const PinholeCamera camera = SmallCamera();
  const cv::Mat labels(camera.height, camera.width, CV_8UC1, cv::Scalar(0));
  Pose nan_pose = Pose::Identity();
  nan_pose.translation().x() = std::nan("");
  EXPECT_NE(ErrorOf([&] {
              map.AddFrame(labels, camera, nan_pose, GroundPlane::Level(1.65));
            }).find("non-finite"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              map.AddFrame(cv::Mat(10, 10, CV_8UC1), camera, Pose::Identity(),
                           GroundPlane::Level(1.65));
            }).find("10x10"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              map.AddFrame(cv::Mat(camera.height, camera.width, CV_16UC1), camera, Pose::Identity(),
                           GroundPlane::Level(1.65));
            }).find("CV_8UC1"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              map.AddFrame(labels, camera, Pose::Identity(), {Vec3(1, 0, 0), 1});
            }).find("tilted"),
            std::string::npos);
  GroundMapOptions bad = TestOptions();
  bad.crf_margin_cells = 64;
  EXPECT_NE(ErrorOf([&] { GroundMap m(Road13(), bad, dir / "x"); }).find("margin"),
            std::string::npos);
}

// A small synthetic street through the whole driver: ground-truth labels, the ground-truth
// plane fit, outputs and the back-projection score; then its bad inputs.
class GroundMapSequenceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir;
    WriteSynthSequence(testing::SmallStreetOptions(8), dir_->path() / "world", NullProgress());
  }
  static void TearDownTestSuite() { delete dir_; }
  static ScratchDir* dir_;
};
ScratchDir* GroundMapSequenceTest::dir_ = nullptr;

TEST_F(GroundMapSequenceTest, MapsTheStreetFromGroundTruth) {
  const Dataset dataset = Dataset::Open(dir_->path() / "world");
  GroundMapSequenceOptions options;
  options.height = GroundMapSequenceOptions::Height::kGroundTruth;
  options.eval_stride = 2;
  const GroundMapSequenceSummary s = BuildGroundMapSequence(dataset, dataset.poses(), options,
                                                            dir_->path() / "map", NullProgress());
  EXPECT_EQ(s.frames, 8);
  EXPECT_EQ(s.plane_fits, 8);
  // The synthetic camera is 1.65 m above the road; the fit to exact depth finds it within 2 cm.
  EXPECT_NEAR(s.mean_height_m, 1.65, 0.02);
  for (const char* file : {"map.png", "map.pgw", "map_labels.png", "confidence.png", "overview.png",
                           "map.json", "evaluation.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir_->path() / "map" / file)) << file;
  }
  ASSERT_TRUE(s.evaluation.contains("after_crf"));
  // A map from exact labels on an (almost) flat street: the back-projection is right except
  // where objects' ground contact and class boundaries are blurred by the 10 cm cells, and where
  // it sends the road seen under a car to the car's footprint. Measured: 92.00 %, the same on
  // every run (95.9 % before ground seen under objects stopped voting, 91.42 % before the
  // footprint offset). The bounds here leave 0.3 points for float differences between CPUs.
  EXPECT_NEAR(s.evaluation["after_crf"]["summary"]["global_accuracy"].get<double>(), 0.9200, 0.003);
  // From above, against the world's own labels (issue 26): the depth vote, with the dataset's
  // exact depth, against the flat-world vote on the same frames.
  ASSERT_TRUE(s.top_down.contains("accuracy"));
  EXPECT_TRUE(std::filesystem::exists(dir_->path() / "map" / "top_down_truth.png"));
  options.map.vote = GroundMapOptions::Vote::kHomography;
  const GroundMapSequenceSummary flat = BuildGroundMapSequence(
      dataset, dataset.poses(), options, dir_->path() / "flat", NullProgress());
  // Measured on these 8 small frames: 99.06 % and 0.30 % of shadow cells (98.32 % and 0.64 %
  // before the footprint offset and with a 2 m overhang; 94.2 % and 0.4 % while the road seen
  // under cars still voted), against 69.75 % and 22.87 % for the flat world.
  EXPECT_NEAR(s.top_down["accuracy"].get<double>(), 0.9906, 0.003);
  EXPECT_NEAR(s.top_down["shadow_share"].get<double>(), 0.0030, 0.001);
  EXPECT_NEAR(flat.top_down["accuracy"].get<double>(), 0.6975, 0.003);
  EXPECT_NEAR(flat.top_down["shadow_share"].get<double>(), 0.2287, 0.003);
}

TEST_F(GroundMapSequenceTest, BadInputErrors) {
  const Dataset dataset = Dataset::Open(dir_->path() / "world");
  GroundMapSequenceOptions options;
  options.labels = {.dir = dir_->path() / "no-labels"};
  EXPECT_NE(ErrorOf([&] {
              BuildGroundMapSequence(dataset, dataset.poses(), options, dir_->path() / "m1",
                                     NullProgress());
            }).find("000000.png"),
            std::string::npos);
  options.labels = {.ground_truth = true};
  std::vector<Pose> poses = dataset.poses();
  EXPECT_NE(ErrorOf([&] {
              BuildGroundMapSequence(dataset, {poses.begin(), poses.end() - 1}, options,
                                     dir_->path() / "m2", NullProgress());
            }).find("7 poses for 8 frames"),
            std::string::npos);
  poses[3].translation().z() = std::nan("");
  EXPECT_NE(ErrorOf([&] {
              BuildGroundMapSequence(dataset, poses, options, dir_->path() / "m3", NullProgress());
            }).find("frame 3 is not finite"),
            std::string::npos);
  options.height = GroundMapSequenceOptions::Height::kStereo;
  EXPECT_NE(ErrorOf([&] {
              BuildGroundMapSequence(dataset, dataset.poses(), options, dir_->path() / "m4",
                                     NullProgress());
            }).find("depth folder"),
            std::string::npos);
}

}  // namespace
}  // namespace semap
