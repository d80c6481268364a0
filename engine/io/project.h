#pragma once
// The project folder: manifest.json (versioned, written atomically) plus one folder per stage.
//
//   PROJECT/manifest.json   {"format": "semap-project", "version": 1, "dataset": {...},
//                            "stages": {"<name>": StageRecord...}, "report": {...}}
//   PROJECT/<stage>/...     the stage's outputs

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace semap {

/// What a finished stage left behind. `key` identifies the inputs and options it ran with, so a
/// later run can tell whether it is still valid.
struct StageRecord {
  std::string key;
  nlohmann::json options = nlohmann::json::object();
  nlohmann::json summary = nlohmann::json::object();
  std::vector<std::string> outputs;  ///< paths relative to the project folder
  double seconds = 0;
  std::string finished_at;  ///< ISO 8601 UTC
};

class Project {
 public:
  static constexpr int kVersion = 1;

  /// Opens PROJECT/manifest.json, or starts a new project when the folder has none. Throws
  /// semap::Error naming the manifest when it is malformed or of another version.
  static Project OpenOrCreate(const std::filesystem::path& dir);
  /// Opens an existing project; throws semap::Error when there is none.
  static Project Open(const std::filesystem::path& dir);

  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path manifest_path() const { return dir_ / "manifest.json"; }
  /// PROJECT/<stage>, created on demand.
  std::filesystem::path StageDir(const std::string& stage) const;

  const nlohmann::json& dataset() const { return dataset_; }
  void SetDataset(nlohmann::json dataset) { dataset_ = std::move(dataset); }

  const std::map<std::string, StageRecord>& stages() const { return stages_; }
  const StageRecord* FindStage(const std::string& stage) const;
  void RecordStage(const std::string& stage, StageRecord record);
  void ForgetStage(const std::string& stage) { stages_.erase(stage); }

  const nlohmann::json& report() const { return report_; }
  void SetReport(nlohmann::json report) { report_ = std::move(report); }

  /// Writes manifest.json atomically.
  void Save() const;

 private:
  std::filesystem::path dir_;
  nlohmann::json dataset_ = nlohmann::json::object();
  std::map<std::string, StageRecord> stages_;
  nlohmann::json report_ = nlohmann::json::object();
};

/// Current UTC time as "YYYY-MM-DDTHH:MM:SSZ".
std::string UtcTimestamp();

}  // namespace semap
