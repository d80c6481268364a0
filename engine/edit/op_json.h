#pragma once
// Reading the fields of an op's JSON form (edit/label_ops.h, edit/mesh_ops.h) with errors that
// name where the op is and what is wrong.

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core/types.hpp>
#include <string>
#include <vector>

#include "core/error.h"

namespace semap::op_json {

[[noreturn]] inline void Fail(const std::string& where, const std::string& problem) {
  throw Error(where + ": " + problem);
}

inline double Number(const nlohmann::json& j, const std::string& where, const char* what) {
  if (!j.is_number()) Fail(where, std::string(what) + " must be a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) Fail(where, std::string(what) + " is not finite");
  return v;
}

inline int Integer(const nlohmann::json& j, const std::string& where, const char* what,
                   std::int64_t lo = -1'000'000, std::int64_t hi = 1'000'000) {
  if (!j.is_number_integer()) Fail(where, std::string(what) + " must be a whole number");
  const auto v = j.get<std::int64_t>();
  if (v < lo || v > hi) Fail(where, std::string(what) + " is out of range");
  return static_cast<int>(v);
}

/// The op's name ("op"), after checking that `j` is an object that has one.
inline std::string OpName(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) Fail(where, "an op must be an object");
  const auto kind = j.find("op");
  if (kind == j.end() || !kind->is_string()) Fail(where, "has no \"op\"");
  return kind->get<std::string>();
}

/// "points": [[x, y], ...].
inline std::vector<cv::Point2d> Points(const nlohmann::json& value, const std::string& where) {
  std::vector<cv::Point2d> points;
  if (!value.is_array()) Fail(where, "\"points\" must be an array of [x, y]");
  for (const auto& p : value) {
    if (!p.is_array() || p.size() != 2) Fail(where, "\"points\" must be an array of [x, y]");
    points.emplace_back(Number(p[0], where, "x"), Number(p[1], where, "y"));
  }
  return points;
}

inline nlohmann::json PointsJson(const std::vector<cv::Point2d>& points) {
  nlohmann::json out = nlohmann::json::array();
  for (const cv::Point2d& p : points) out.push_back({p.x, p.y});
  return out;
}

}  // namespace semap::op_json
