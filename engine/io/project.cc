#include "io/project.h"

#include <chrono>
#include <ctime>

#include "core/error.h"
#include "io/atomic_file.h"

namespace semap {
namespace fs = std::filesystem;
using Json = nlohmann::json;

Project Project::OpenOrCreate(const fs::path& dir) {
  if (fs::exists(dir / "manifest.json")) return Open(dir);
  EnsureWritableDir(dir);
  Project project;
  project.dir_ = dir;
  return project;
}

Project Project::Open(const fs::path& dir) {
  const fs::path path = dir / "manifest.json";
  Json j;
  try {
    j = Json::parse(ReadFileBytes(path));
  } catch (const Json::exception& e) {
    throw Error(path, std::string("invalid JSON: ") + e.what());
  }
  Project project;
  project.dir_ = dir;
  try {
    if (j.at("format").get<std::string>() != "semap-project") {
      throw Error(path, "not a Semap project manifest");
    }
    const int version = j.at("version").get<int>();
    if (version != kVersion) {
      throw Error(path, "project version " + std::to_string(version) +
                            " is not supported (this "
                            "Semap reads version " +
                            std::to_string(kVersion) + ")");
    }
    project.dataset_ = j.value("dataset", Json::object());
    project.report_ = j.value("report", Json::object());
    const Json stages = j.value("stages", Json::object());
    for (const auto& [name, s] : stages.items()) {
      StageRecord r;
      r.key = s.at("key").get<std::string>();
      r.options = s.value("options", Json::object());
      r.summary = s.value("summary", Json::object());
      r.outputs = s.value("outputs", std::vector<std::string>{});
      r.seconds = s.value("seconds", 0.0);
      r.finished_at = s.value("finished_at", "");
      project.stages_[name] = std::move(r);
    }
  } catch (const Json::exception& e) {
    throw Error(path, std::string("malformed project manifest: ") + e.what());
  }
  return project;
}

fs::path Project::StageDir(const std::string& stage) const {
  const fs::path dir = dir_ / stage;
  EnsureWritableDir(dir);
  return dir;
}

const StageRecord* Project::FindStage(const std::string& stage) const {
  auto it = stages_.find(stage);
  return it == stages_.end() ? nullptr : &it->second;
}

void Project::RecordStage(const std::string& stage, StageRecord record) {
  stages_[stage] = std::move(record);
}

void Project::Save() const {
  Json stages = Json::object();
  for (const auto& [name, r] : stages_) {
    stages[name] = {{"key", r.key},         {"options", r.options}, {"summary", r.summary},
                    {"outputs", r.outputs}, {"seconds", r.seconds}, {"finished_at", r.finished_at}};
  }
  const Json j = {{"format", "semap-project"},
                  {"version", kVersion},
                  {"dataset", dataset_},
                  {"stages", stages},
                  {"report", report_}};
  WriteTextFileAtomically(manifest_path(), j.dump(2) + "\n");
}

std::string UtcTimestamp() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buffer;
}

}  // namespace semap
