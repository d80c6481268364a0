#pragma once
// KITTI odometry text formats: calib.txt, poses (3x4 row-major cam0-to-world per line),
// times.txt, velodyne .bin scans.

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/pose.h"

namespace semap {

struct KittiCalib {
  std::map<std::string, Mat34> projections;  ///< "P0".."P3": rectified projection matrices
  std::optional<Mat34> velo_to_cam;          ///< "Tr": velodyne to cam0
};

/// Plausible values (docs/file-formats.md): a projection's focal lengths in pixels, a pose's
/// distance from the origin in metres.
inline constexpr double kMinFocalPx = 1, kMaxFocalPx = 1e6, kMaxTranslationM = 1e7;

/// Throws semap::Error naming the file and line when a line is malformed (e.g. 11 numbers) or
/// a focal length is outside [kMinFocalPx, kMaxFocalPx].
KittiCalib ReadKittiCalib(const std::filesystem::path& path);
void WriteKittiCalib(const std::filesystem::path& path, const KittiCalib& calib);

/// One pose per line (world_from_cam0). Throws semap::Error naming file and line for a wrong
/// count of numbers, a NaN/inf, a non-rotation or a translation beyond kMaxTranslationM.
std::vector<Pose> ReadKittiPoses(const std::filesystem::path& path);
void WriteKittiPoses(const std::filesystem::path& path, const std::vector<Pose>& world_from_cam);

/// Timestamps in seconds, one per line, non-decreasing.
std::vector<double> ReadKittiTimes(const std::filesystem::path& path);
void WriteKittiTimes(const std::filesystem::path& path, const std::vector<double>& times_s);

/// A velodyne scan: x, y, z in metres (velodyne frame) and reflectance, float32 each. Throws
/// semap::Error when the file size is not a multiple of 16 bytes (truncated) or it is empty.
std::vector<Eigen::Vector4f> ReadVelodyneScan(const std::filesystem::path& path);
void WriteVelodyneScan(const std::filesystem::path& path,
                       const std::vector<Eigen::Vector4f>& points);

}  // namespace semap
