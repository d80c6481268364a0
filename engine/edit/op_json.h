#pragma once
// Reading the fields of an op's JSON form (edit/label_ops.h, edit/mesh_ops.h) with errors that
// name where the op is and what is wrong.

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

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

}  // namespace semap::op_json
