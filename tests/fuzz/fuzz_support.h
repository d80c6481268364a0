#pragma once
// What every libFuzzer target shares (docs/reliability.md). A reader's contract for bad input
// is a semap::Error naming the file (or semap::Cancelled); anything else escaping the reader,
// a crash, a leak, undefined behaviour or a hang, is a finding that libFuzzer reports.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "core/error.h"

namespace semap::fuzz {

/// A folder of this process's own for the files the readers open, removed at exit.
inline const std::filesystem::path& ScratchDir() {
  // Never destroyed: the exit handler is registered before the path is constructed, so it runs
  // after a static path's destructor would have (ASan caught the use after free).
  static const std::filesystem::path* const dir = [] {
    std::string pattern = (std::filesystem::temp_directory_path() / "semap-fuzz-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) std::abort();
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(ScratchDir(), ec);
    });
    return new std::filesystem::path(pattern);
  }();
  return *dir;
}

/// Writes the input to ScratchDir()/`name` and returns its path.
inline std::filesystem::path WriteInput(const std::uint8_t* data, std::size_t size,
                                        const std::string& name) {
  const std::filesystem::path path = ScratchDir() / name;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// Runs `read`, swallowing the one exception a reader may throw: semap::Error (Cancelled is one).
template <class Read>
void Expecting(Read&& read) {
  try {
    read();
  } catch (const Error&) {
  }
}

/// The input as JSON, or nullopt when it is not JSON (a JSON reader's own parse is fuzzed by
/// the targets that read files).
inline std::optional<nlohmann::json> ParseJson(const std::uint8_t* data, std::size_t size) {
  nlohmann::json j =
      nlohmann::json::parse(std::string_view(reinterpret_cast<const char*>(data), size), nullptr,
                            /*allow_exceptions=*/false);
  if (j.is_discarded()) return std::nullopt;
  return j;
}

}  // namespace semap::fuzz
