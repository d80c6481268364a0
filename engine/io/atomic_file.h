#pragma once
// Outputs are written atomically: into a temporary file beside the target, renamed over it only
// when complete, so a crash or error never leaves a half-written output.

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>

namespace semap {

/// A temporary path beside `target` ("<dir>/.<name>.partial-<random><ext>", same extension so
/// that extension-driven writers such as cv::imwrite pick the right format). Commit() renames it
/// over the target; the destructor removes it when Commit() was not reached.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  /// Renames the temporary file over the target; throws semap::Error naming the target.
  void Commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

/// Whether `path` names an AtomicFile's temporary file: one that a killed process left behind
/// when it is not being written.
bool IsAtomicTempFile(const std::filesystem::path& path);

/// Streams `write` into `target` atomically (binary mode). Creates missing parent folders;
/// throws semap::Error naming the target when it cannot be written.
void WriteFileAtomically(const std::filesystem::path& target,
                         const std::function<void(std::ostream&)>& write);
void WriteTextFileAtomically(const std::filesystem::path& target, const std::string& text);

/// Creates `dir` and its parents; throws semap::Error naming it when that fails or it is not
/// writable.
void EnsureWritableDir(const std::filesystem::path& dir);

/// The whole file as bytes; throws semap::Error naming it when missing or unreadable.
std::string ReadFileBytes(const std::filesystem::path& path);

}  // namespace semap
