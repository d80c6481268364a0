#include "edit/annotation_store.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>
#include <sstream>

#include "core/checksum.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/frame_labels.h"
#include "io/image_io.h"
#include "io/json_fields.h"
#include "io/label_image.h"

namespace semap {
namespace fs = std::filesystem;

namespace {

std::string Size(const cv::Mat& m) { return std::to_string(m.cols) + "x" + std::to_string(m.rows); }

// Appends `text` to `path` and makes it durable before returning.
void AppendDurably(const fs::path& path, const std::string& text) {
  EnsureWritableDir(path.parent_path());
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(path, std::string("cannot open the journal: ") + std::strerror(errno));
  size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      throw Error(path, "cannot write the journal: " + why);
    }
    written += static_cast<size_t>(n);
  }
  const bool synced = ::fdatasync(fd) == 0;
  ::close(fd);
  if (!synced) throw Error(path, "cannot sync the journal to the disk");
}

}  // namespace

std::uint64_t AnnotationStore::FileHash(const fs::path& path) {
  if (!fs::exists(path)) return 0;
  return Fnv1a(ReadFileBytes(path));
}

std::optional<FrameAnnotation> AnnotationStore::Read(const std::string& stem, cv::Size size) const {
  const fs::path labels_path = layout_.AnnotationLabels(stem);
  if (!fs::exists(labels_path)) return std::nullopt;
  FrameAnnotation a;
  a.labels = ReadLabelIndexImage(labels_path, labels_);
  if (!size.empty() && a.labels.size() != size) {
    throw Error(labels_path, "is " + Size(a.labels) + "; the frame is " +
                                 std::to_string(size.width) + "x" + std::to_string(size.height));
  }
  const fs::path instances_path = layout_.AnnotationInstances(stem);
  if (fs::exists(instances_path)) {
    a.instances = ReadImage(instances_path, ImageMode::kUnchanged);
    if (a.instances.type() != CV_16UC1 || a.instances.size() != a.labels.size()) {
      throw Error(instances_path, "must be a 16-bit one-channel image of the frame's size (" +
                                      Size(a.labels) + ")");
    }
  } else {
    a.instances = cv::Mat(a.labels.size(), CV_16UC1, cv::Scalar(0));
  }
  return a;
}

void AnnotationStore::Write(const std::string& stem, const FrameAnnotation& annotation) const {
  WriteImage(layout_.AnnotationInstances(stem), annotation.instances, 1);
  WriteImage(layout_.AnnotationLabels(stem), annotation.labels, 1);
  ClearJournal(stem);
}

std::map<std::string, FrameStatus> AnnotationStore::ReadStatus() const {
  std::map<std::string, FrameStatus> status;
  const fs::path path = layout_.AnnotationStatus();
  if (!fs::exists(path)) return status;
  const nlohmann::json j = json::ReadFile(path);
  if (!json::Has(j, "format", "semap-annotation-status")) {
    throw Error(path, "is not a Semap annotation status file");
  }
  if (!j.contains("frames") || !j["frames"].is_object()) throw Error(path, "has no \"frames\"");
  if (j.contains("label_set") && j["label_set"] != labels_.name()) {
    throw Error(path, "these labels are of the label set " + j["label_set"].dump() + ", not \"" +
                          labels_.name() + "\"");
  }
  for (const auto& [stem, value] : j["frames"].items()) {
    if (!value.is_string()) throw Error(path, "frame " + stem + ": the status must be a string");
    try {
      status[stem] = ParseFrameStatus(value.get<std::string>());
    } catch (const Error& e) {
      throw Error(path, "frame " + stem + ": " + e.what());
    }
  }
  return status;
}

void AnnotationStore::WriteStatus(const std::map<std::string, FrameStatus>& status) const {
  nlohmann::json frames = nlohmann::json::object();
  for (const auto& [stem, s] : status) frames[stem] = FrameStatusName(s);
  const nlohmann::json j = {{"format", "semap-annotation-status"},
                            {"version", 1},
                            {"label_set", labels_.name()},
                            {"frames", frames}};
  WriteTextFileAtomically(layout_.AnnotationStatus(), j.dump(1) + "\n");
}

void AppendJournalEntry(const fs::path& journal, const fs::path& base_file,
                        const nlohmann::json& entry) {
  std::string text;
  if (!fs::exists(journal) || fs::file_size(journal) == 0) {
    text = nlohmann::json({{"journal", 1}, {"base", AnnotationStore::FileHash(base_file)}}).dump() +
           "\n";
  }
  text += entry.dump() + "\n";
  AppendDurably(journal, text);
}

std::vector<JournalEntry> ReadJournalEntries(const fs::path& journal, const fs::path& base_file) {
  std::vector<JournalEntry> entries;
  if (!fs::exists(journal)) return entries;
  std::istringstream in(ReadFileBytes(journal));
  std::string line;
  if (!std::getline(in, line)) return entries;
  const auto header = nlohmann::json::parse(line, nullptr, false);
  if (header.is_discarded() || !header.is_object() || !header.contains("base") ||
      !header["base"].is_number_unsigned() ||
      header["base"].get<std::uint64_t>() != AnnotationStore::FileHash(base_file)) {
    return entries;  // stale: the file was saved after the journal began
  }
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded()) {
      if (in.peek() == EOF) break;  // a line torn by the crash: the op never counted as done
      throw Error(journal, "line " + std::to_string(number) + " is not JSON");
    }
    entries.push_back({std::move(j), journal.string() + ": line " + std::to_string(number)});
  }
  return entries;
}

void AnnotationStore::AppendJournal(const std::string& stem, const LabelOp& op) const {
  AppendJournalEntry(layout_.AnnotationJournal(stem), layout_.AnnotationLabels(stem), op.ToJson());
}

std::vector<LabelOp> AnnotationStore::ReadJournal(const std::string& stem) const {
  std::vector<LabelOp> ops;
  for (const JournalEntry& e :
       ReadJournalEntries(layout_.AnnotationJournal(stem), layout_.AnnotationLabels(stem))) {
    ops.push_back(LabelOp::FromJson(e.json, e.where));
  }
  return ops;
}

void WriteLabelExport(const FrameAnnotation& annotation, const LabelSet& labels,
                      const fs::path& out, const std::string& stem) {
  WriteImage(LabelIndexPath(out, stem), annotation.labels);
  WriteImage(LabelColorPath(out, stem), ColorizeLabels(annotation.labels, labels));
  WriteImage(out / "instances" / (stem + ".png"), annotation.instances);
}

std::optional<std::string> AnnotationLabelSet(const ProjectLayout& layout) {
  const fs::path path = layout.AnnotationStatus();
  if (!fs::exists(path)) return std::nullopt;
  const auto j = nlohmann::json::parse(ReadFileBytes(path), nullptr, false);
  if (!j.is_object() || !j.contains("label_set") || !j["label_set"].is_string()) {
    throw Error(path, "names no label set");
  }
  return j["label_set"].get<std::string>();
}

int AnnotationStore::Export(const std::vector<std::string>& stems, const fs::path& out) const {
  const std::map<std::string, FrameStatus> status = ReadStatus();
  nlohmann::json frames = nlohmann::json::array();
  const int void_id = labels_.has_void() ? labels_.void_id() : 255;
  for (const std::string& stem : stems) {
    const auto annotation = Read(stem);
    if (!annotation) continue;
    WriteLabelExport(*annotation, labels_, out, stem);
    const auto it = status.find(stem);
    const double labelled = 100.0 * cv::countNonZero(annotation->labels != void_id) /
                            static_cast<double>(annotation->labels.total());
    frames.push_back(
        {{"stem", stem},
         {"status", FrameStatusName(it != status.end() ? it->second : FrameStatus::kInProgress)},
         {"labelled_pct", std::round(labelled * 10) / 10}});
  }
  WriteTextFileAtomically(
      out / "frames.json",
      nlohmann::json({{"label_set", labels_.name()}, {"frames", frames}}).dump(1) + "\n");
  return static_cast<int>(frames.size());
}

void AnnotationStore::ClearJournal(const std::string& stem) const {
  std::error_code ec;
  fs::remove(layout_.AnnotationJournal(stem), ec);
  if (ec) throw Error(layout_.AnnotationJournal(stem), "cannot remove: " + ec.message());
}

}  // namespace semap
