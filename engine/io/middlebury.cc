#include "io/middlebury.h"

#include <cmath>
#include <map>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/text_parse.h"

namespace semap {
namespace {

Mat3 ParseMatrix(const std::string& value, const std::filesystem::path& path, int line,
                 const std::string& key) {
  std::string text = value;
  for (char& c : text) {
    if (c == '[' || c == ']' || c == ';') c = ' ';
  }
  const auto numbers = ParseNumbers(text, path, line);
  if (numbers.size() != 9) {
    throw Error(path, "line " + std::to_string(line) + " (" + key +
                          "): expected a 3x3 matrix [a b c; d e f; g h i], found " +
                          std::to_string(numbers.size()) + " numbers");
  }
  Mat3 m;
  for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = numbers[i];
  return m;
}

}  // namespace

MiddleburyCalib ReadMiddleburyCalib(const std::filesystem::path& path) {
  std::map<std::string, std::pair<std::string, int>> values;
  int line_number = 0;
  for (const std::string& line : SplitLines(ReadFileBytes(path))) {
    ++line_number;
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const size_t eq = line.find('=');
    if (eq == std::string::npos) {
      throw Error(path, "line " + std::to_string(line_number) + ": expected 'key=value'");
    }
    values[line.substr(0, eq)] = {line.substr(eq + 1), line_number};
  }
  auto get = [&](const std::string& key) -> const std::pair<std::string, int>& {
    auto it = values.find(key);
    if (it == values.end()) throw Error(path, "missing '" + key + "='");
    return it->second;
  };
  auto scalar = [&](const std::string& key) {
    const auto& [text, line] = get(key);
    const auto numbers = ParseNumbers(text, path, line);
    if (numbers.size() != 1 || !std::isfinite(numbers[0])) {
      throw Error(path, "line " + std::to_string(line) + " (" + key + "): expected one number");
    }
    return numbers[0];
  };
  MiddleburyCalib calib;
  calib.cam0 = ParseMatrix(get("cam0").first, path, get("cam0").second, "cam0");
  calib.cam1 = ParseMatrix(get("cam1").first, path, get("cam1").second, "cam1");
  calib.doffs = scalar("doffs");
  calib.baseline_mm = scalar("baseline");
  // Whole numbers in [lo, hi], checked before the cast (ndisp=2147483647 became negative).
  auto whole = [&](const std::string& key, double lo, double hi) {
    const double v = scalar(key);
    if (v != std::floor(v) || v < lo || v > hi) {
      throw Error(path, "line " + std::to_string(get(key).second) + " (" + key +
                            "): " + get(key).first + " is not a whole number in " +
                            std::to_string(static_cast<long long>(lo)) + ".." +
                            std::to_string(static_cast<long long>(hi)));
    }
    return static_cast<int>(v);
  };
  calib.width = whole("width", 1, kMaxMiddleburySide);
  calib.height = whole("height", 1, kMaxMiddleburySide);
  // A disparity range wider than the image searches nothing more (ndisp=100000 hung).
  if (values.count("ndisp")) calib.ndisp = whole("ndisp", 0, calib.width);
  if (!calib.cam0.allFinite() || !calib.cam1.allFinite()) {
    throw Error(path, "cam0 and cam1 must be finite numbers");
  }
  if (!(calib.cam0(0, 0) > 0) || !(calib.baseline_mm > 0)) {
    throw Error(path, "focal length and baseline must be positive");
  }
  for (const Mat3* cam : {&calib.cam0, &calib.cam1}) {
    if (!((*cam)(0, 2) >= 0 && (*cam)(0, 2) <= calib.width && (*cam)(1, 2) >= 0 &&
          (*cam)(1, 2) <= calib.height)) {
      throw Error(path, std::string(cam == &calib.cam0 ? "cam0" : "cam1") +
                            ": the principal point lies outside the " +
                            std::to_string(calib.width) + "x" + std::to_string(calib.height) +
                            " image");
    }
  }
  return calib;
}

}  // namespace semap
