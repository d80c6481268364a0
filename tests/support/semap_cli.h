#pragma once
// The semap binary of this build (SEMAP_BINARY, defined by the test's CMake target) run as a
// user runs it, and the JSON figures it printed.

#include <nlohmann/json.hpp>
#include <string>

#include "testing.h"

namespace semap::testing {

/// Runs `semap ARGUMENTS`, after `prefix` (e.g. an environment assignment).
inline CommandResult Semap(const std::string& arguments, const std::string& prefix = "") {
  return RunCommand(prefix + SEMAP_BINARY + " " + arguments);
}

/// The JSON object a command printed last (its figures), after its progress lines.
inline nlohmann::json PrintedJson(const CommandResult& r) {
  const size_t start = r.output.rfind("\n{\n");
  return nlohmann::json::parse(r.output.substr(start == std::string::npos ? 0 : start + 1));
}

}  // namespace semap::testing
