#include "io/kitti.h"

#include <cmath>
#include <cstring>
#include <sstream>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/text_parse.h"

namespace semap {
namespace {

Mat34 ToMatrix34(const std::vector<double>& v) {
  Mat34 m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = v[4 * r + c];
  }
  return m;
}

std::string FormatMatrix34(const Mat34& m) {
  std::string s;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      if (!s.empty()) s += ' ';
      s += FormatNumber(m(r, c));
    }
  }
  return s;
}

std::string LineLabel(int line_number, const std::string& key) {
  return "line " + std::to_string(line_number) + (key.empty() ? "" : " (" + key + ")");
}

}  // namespace

KittiCalib ReadKittiCalib(const std::filesystem::path& path) {
  const auto lines = SplitLines(ReadFileBytes(path));
  KittiCalib calib;
  int line_number = 0;
  for (const std::string& line : lines) {
    ++line_number;
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) {
      throw Error(path, LineLabel(line_number, "") + ": expected 'NAME: 12 numbers'");
    }
    const std::string key = line.substr(0, colon);
    const auto numbers = ParseNumbers(std::string_view(line).substr(colon + 1), path, line_number);
    if (numbers.size() != 12) {
      throw Error(path, LineLabel(line_number, key) +
                            ": expected 12 numbers (a 3x4 matrix), found " +
                            std::to_string(numbers.size()));
    }
    for (double v : numbers) {
      if (!std::isfinite(v)) throw Error(path, LineLabel(line_number, key) + ": NaN or inf value");
    }
    if (key == "Tr" || key == "Tr_velo_to_cam") {
      calib.velo_to_cam = ToMatrix34(numbers);
    } else if (key.size() == 2 && key[0] == 'P' && key[1] >= '0' && key[1] <= '3') {
      if (calib.projections.count(key)) {
        throw Error(path, LineLabel(line_number, key) + ": " + key + " given twice");
      }
      // A focal length of 1e308 or 1e-300 pixels gave a baseline printed as 0.0000 m.
      for (const double f : {numbers[0], numbers[5]}) {
        if (!(f >= kMinFocalPx && f <= kMaxFocalPx)) {
          throw Error(path, LineLabel(line_number, key) + ": focal length " + std::to_string(f) +
                                " pixels is outside 1..1000000");
        }
      }
      calib.projections[key] = ToMatrix34(numbers);
    }
    // Other keys (e.g. Tr_imu_to_velo) are legal and not needed.
  }
  if (calib.projections.empty()) throw Error(path, "no projection matrices (P0..P3) found");
  return calib;
}

void WriteKittiCalib(const std::filesystem::path& path, const KittiCalib& calib) {
  std::string text;
  for (const auto& [name, p] : calib.projections) text += name + ": " + FormatMatrix34(p) + "\n";
  if (calib.velo_to_cam) text += "Tr: " + FormatMatrix34(*calib.velo_to_cam) + "\n";
  WriteTextFileAtomically(path, text);
}

std::vector<Pose> ReadKittiPoses(const std::filesystem::path& path) {
  const auto lines = SplitLines(ReadFileBytes(path));
  std::vector<Pose> poses;
  int line_number = 0;
  for (const std::string& line : lines) {
    ++line_number;
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const auto numbers = ParseNumbers(line, path, line_number);
    if (numbers.size() != 12) {
      throw Error(path, LineLabel(line_number, "") + ": expected 12 numbers (a 3x4 pose), found " +
                            std::to_string(numbers.size()));
    }
    const Mat34 m = ToMatrix34(numbers);
    if (!m.allFinite())
      throw Error(path, LineLabel(line_number, "") + ": pose contains NaN or inf");
    if (!IsValidPose(m, 1e-2)) {
      throw Error(path, LineLabel(line_number, "") + ": the 3x3 part is not a rotation matrix");
    }
    if (m.col(3).norm() > kMaxTranslationM) {
      throw Error(path, LineLabel(line_number, "") + ": translation of " +
                            std::to_string(m.col(3).norm()) + " m is beyond " +
                            std::to_string(static_cast<long long>(kMaxTranslationM)) + " m");
    }
    poses.push_back(PoseFromMatrix34(m));
  }
  if (poses.empty()) throw Error(path, "no poses in file");
  return poses;
}

void WriteKittiPoses(const std::filesystem::path& path, const std::vector<Pose>& world_from_cam) {
  std::string text;
  for (const Pose& pose : world_from_cam) {
    if (!pose.matrix().allFinite()) throw Error(path, "refusing to write a pose with NaN or inf");
    text += FormatMatrix34(Matrix34FromPose(pose)) + "\n";
  }
  WriteTextFileAtomically(path, text);
}

std::vector<double> ReadKittiTimes(const std::filesystem::path& path) {
  const auto lines = SplitLines(ReadFileBytes(path));
  std::vector<double> times;
  int line_number = 0;
  for (const std::string& line : lines) {
    ++line_number;
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const auto numbers = ParseNumbers(line, path, line_number);
    if (numbers.size() != 1 || !std::isfinite(numbers[0])) {
      throw Error(path, LineLabel(line_number, "") + ": expected one finite timestamp in seconds");
    }
    if (!times.empty() && numbers[0] < times.back()) {
      throw Error(path, LineLabel(line_number, "") + ": timestamps go backwards");
    }
    times.push_back(numbers[0]);
  }
  return times;
}

void WriteKittiTimes(const std::filesystem::path& path, const std::vector<double>& times_s) {
  std::string text;
  for (double t : times_s) text += FormatNumber(t) + "\n";
  WriteTextFileAtomically(path, text);
}

std::vector<Eigen::Vector4f> ReadVelodyneScan(const std::filesystem::path& path) {
  const std::string bytes = ReadFileBytes(path);
  if (bytes.empty()) throw Error(path, "empty velodyne scan");
  if (bytes.size() % (4 * sizeof(float)) != 0) {
    throw Error(path, "truncated velodyne scan: " + std::to_string(bytes.size()) +
                          " bytes is not a multiple of 16 (x, y, z, reflectance as float32)");
  }
  std::vector<Eigen::Vector4f> points(bytes.size() / (4 * sizeof(float)));
  std::memcpy(static_cast<void*>(points.data()), bytes.data(), bytes.size());
  return points;
}

void WriteVelodyneScan(const std::filesystem::path& path,
                       const std::vector<Eigen::Vector4f>& points) {
  WriteFileAtomically(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(points.data()),
              static_cast<std::streamsize>(points.size() * sizeof(Eigen::Vector4f)));
  });
}

}  // namespace semap
