#include "pipeline/pipeline_config.h"

#include "core/error.h"

namespace semap {

nlohmann::json PipelineConfig::Slice(std::initializer_list<const char*> keys) const {
  const nlohmann::json all = ToJson();
  nlohmann::json part = nlohmann::json::object();
  for (const char* key : keys) {
    SEMAP_CHECK(all.contains(key)) << "PipelineConfig has no key " << key;
    part[key] = all[key];
  }
  return part;
}

PipelineConfig PipelineConfig::FromProject(const Project& project) {
  nlohmann::json merged = nlohmann::json::object();
  std::map<std::string, std::string> recorded_by;  // key -> the stage that recorded it
  for (const auto& [stage, record] : project.stages()) {
    if (!record.options.is_object()) {
      throw Error(project.manifest_path(), "stages." + stage + ".options is not an object");
    }
    for (const auto& [key, value] : record.options.items()) {
      const auto it = merged.find(key);
      if (it != merged.end() && *it != value) {
        throw Error(project.manifest_path(),
                    "stages " + recorded_by[key] + " and " + stage + " ran with different \"" +
                        key + "\" (" + it->dump() + " and " + value.dump() +
                        "); re-run one of them so that the project is consistent");
      }
      merged[key] = value;
      recorded_by.emplace(key, stage);
    }
  }
  return FromJson(merged, project.manifest_path().string() + ": the stages' options");
}

}  // namespace semap
