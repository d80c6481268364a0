#pragma once
// The hand labels of a project on disk (ProjectLayout's annotations/ folder), written so that
// work survives a crash:
//   labels/<stem>.png      uint8 class ids of the label set (void where unlabelled)
//   instances/<stem>.png   uint16 instance ids of countable classes (0 = none)
//   status.json            {"format": "semap-annotation-status", "version": 1, "label_set",
//                           "frames": {"<stem>": "empty" | "in progress" | "done"}}
//   journal/<stem>.jsonl   the operations since the frame was last saved, one LabelOp JSON per
//                          line after a header {"journal": 1, "base": <hash of the saved labels
//                          file, or 0 when there was none>}
// Every file is written atomically (temp + rename; instances before labels). A journal line is
// flushed to the disk before the operation counts as done. After a crash the journal replays
// onto the saved files it was started from; a journal whose base no longer matches (the crash
// came after the save's rename) is stale and is dropped. A torn last line is ignored.

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/label_set.h"
#include "edit/label_ops.h"
#include "io/project.h"

namespace semap {

/// Writes one frame's labels as index/<stem>.png, color/<stem>.png and instances/<stem>.png
/// under `out` (io/frame_labels.h's layout, with the instances beside it), atomically.
void WriteLabelExport(const FrameAnnotation& annotation, const LabelSet& labels,
                      const std::filesystem::path& out, const std::string& stem);

/// One entry of a journal (below), with where it is ("FILE: line N") for error messages.
struct JournalEntry {
  nlohmann::json json;
  std::string where;
};
/// Appends `entry` to the journal at `journal`, starting it (the header line) against the
/// current bytes of `base_file` when it is new; flushed and synced before returning.
void AppendJournalEntry(const std::filesystem::path& journal,
                        const std::filesystem::path& base_file, const nlohmann::json& entry);
/// The journal's entries when it applies to `base_file` as it is now; empty when there is none
/// or it is stale. A torn last line is dropped; a malformed earlier one is an error.
std::vector<JournalEntry> ReadJournalEntries(const std::filesystem::path& journal,
                                             const std::filesystem::path& base_file);

/// The label set a project's hand labels were made with (status.json), nullopt without any.
std::optional<std::string> AnnotationLabelSet(const ProjectLayout& layout);

class AnnotationStore {
 public:
  AnnotationStore(ProjectLayout layout, LabelSet labels)
      : layout_(std::move(layout)), labels_(std::move(labels)) {}

  const ProjectLayout& layout() const { return layout_; }
  const LabelSet& labels() const { return labels_; }

  /// The saved annotation of frame `stem`, nullopt when there is none. Throws semap::Error
  /// naming the file when it is not `size` (an empty size accepts any), not the right type, or
  /// holds ids outside the set.
  std::optional<FrameAnnotation> Read(const std::string& stem, cv::Size size = {}) const;
  /// Saves both images atomically and drops the frame's journal.
  void Write(const std::string& stem, const FrameAnnotation& annotation) const;

  std::map<std::string, FrameStatus> ReadStatus() const;
  void WriteStatus(const std::map<std::string, FrameStatus>& status) const;

  /// Appends `op` to the frame's journal (starting it against the saved labels when it is the
  /// first), flushed and synced before returning. Throws semap::Error when the disk refuses.
  void AppendJournal(const std::string& stem, const LabelOp& op) const;
  /// The journal's operations when it applies to the saved labels; empty when there is none or
  /// it is stale.
  std::vector<LabelOp> ReadJournal(const std::string& stem) const;
  void ClearJournal(const std::string& stem) const;

  /// Hash of a file's bytes (FNV-1a 64), 0 when it does not exist.
  static std::uint64_t FileHash(const std::filesystem::path& path);

  /// Writes every saved annotation of `stems` (in that order) into `out` as
  /// index/<stem>.png, color/<stem>.png, instances/<stem>.png (16-bit) and frames.json
  /// ({"label_set", "frames": [{"stem", "status", "labelled_pct"}]}). Returns the frames
  /// written.
  int Export(const std::vector<std::string>& stems, const std::filesystem::path& out) const;

 private:
  ProjectLayout layout_;
  LabelSet labels_;
};

}  // namespace semap
