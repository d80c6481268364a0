#include "io/atomic_file.h"

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <system_error>

#include "core/error.h"

namespace semap {

namespace {

constexpr char kTempMark[] = ".partial-";

// Fault injection for the kill tests (tests/kill_test.cc): with SEMAP_KILL_AT_COMMIT=N in the
// environment, the process kills itself at its N-th commit, its temporary file written and not
// yet renamed, the moment a kill leaves the most behind.
void KillAtCommitWhenAsked() {
  static const long kill_at = [] {
    const char* value = std::getenv("SEMAP_KILL_AT_COMMIT");
    return value != nullptr ? std::atol(value) : 0L;
  }();
  static std::atomic<long> commits{0};
  if (kill_at > 0 && ++commits == kill_at) std::raise(SIGKILL);
}

}  // namespace

bool IsAtomicTempFile(const std::filesystem::path& path) {
  const std::string name = path.filename().string();
  return name.starts_with(".") && name.find(kTempMark) != std::string::npos;
}

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  static thread_local std::mt19937_64 rng{std::random_device{}()};
  const auto dir = target_.has_parent_path() ? target_.parent_path() : std::filesystem::path(".");
  EnsureWritableDir(dir);
  std::ostringstream name;
  name << "." << target_.stem().string() << kTempMark << std::hex << rng()
       << target_.extension().string();
  temp_ = dir / name.str();
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
  }
}

void AtomicFile::Commit() {
  KillAtCommitWhenAsked();
  std::error_code ec;
  std::filesystem::rename(temp_, target_, ec);
  if (ec) throw Error(target_, "cannot write file: " + ec.message());
  committed_ = true;
}

void WriteFileAtomically(const std::filesystem::path& target,
                         const std::function<void(std::ostream&)>& write) {
  AtomicFile file(target);
  {
    std::ofstream out(file.temp_path(), std::ios::binary | std::ios::trunc);
    if (!out) throw Error(target, "cannot create file (is the folder writable?)");
    write(out);
    out.flush();
    if (!out) throw Error(target, "write failed (disk full?)");
  }
  file.Commit();
}

void WriteTextFileAtomically(const std::filesystem::path& target, const std::string& text) {
  WriteFileAtomically(target, [&](std::ostream& out) { out << text; });
}

void EnsureWritableDir(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir, "cannot create folder: " + ec.message());
  if (!std::filesystem::is_directory(dir)) throw Error(dir, "exists but is not a folder");
}

std::string ReadFileBytes(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(path, "file not found");
  if (std::filesystem::is_directory(path, ec)) throw Error(path, "is a folder, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "cannot open file for reading");
  // One read into a buffer of the file's size: streaming through an ostringstream took 0.42 s
  // of the 0.52 s to read the demo's 38 MB mesh.
  const uintmax_t size = std::filesystem::file_size(path, ec);
  std::string bytes(ec ? 0 : size, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  bytes.resize(static_cast<size_t>(in.gcount()));
  // Whatever the size did not announce (a pipe, a /proc file, a file still growing).
  if (in) {
    std::ostringstream rest;
    rest << in.rdbuf();
    bytes += rest.str();
  }
  if (in.bad()) throw Error(path, "read error");
  return bytes;
}

}  // namespace semap
