#pragma once
// Helpers shared by all tests: a scratch folder per test and access to ../shared/data.

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>

namespace semap::testing {

/// ../shared/data relative to the repository (SEMAP_SHARED_DATA overrides).
std::filesystem::path SharedDataDir();

/// Skips the current test with a message when ../shared/data/<relative> is absent.
#define SEMAP_REQUIRE_SHARED_DATA(relative)                                            \
  do {                                                                                 \
    if (!std::filesystem::exists(::semap::testing::SharedDataDir() / (relative))) {    \
      GTEST_SKIP() << "real data " << (::semap::testing::SharedDataDir() / (relative)) \
                   << " is absent; skipping";                                          \
    }                                                                                  \
  } while (0)

/// A fresh empty folder removed when the object goes out of scope.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// The message of the semap::Error that `f` throws, or "no error" when it throws none.
std::string ErrorOf(const std::function<void()>& f);

/// What a shell command printed (stdout and stderr) and its exit code (-1 when it did not exit).
struct CommandResult {
  int exit_code = -1;
  std::string output;
};
CommandResult RunCommand(const std::string& command);

/// Writes `bytes` to `path` (creating parent folders).
void WriteFile(const std::filesystem::path& path, const std::string& bytes);
std::string ReadFile(const std::filesystem::path& path);

}  // namespace semap::testing
