#include "pipeline/pipeline_config.h"

#include <vector>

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

namespace {

// Options added after projects were made with an older Semap, with the value that Semap ran
// with: a stage record that holds the option's parent but not the option read it this way, not
// as today's default.
struct AddedOption {
  const char* parent;
  const char* key;
  nlohmann::json then;
};
const std::vector<AddedOption>& AddedOptions() {
  static const std::vector<AddedOption> added = {
      {"stereo", "subpixel", "parabola"},                                     // 2026-12-25
      {"labelling", "network", {{"scales", nlohmann::json::array({1.0})}}}};  // 2026-12-25
  return added;
}

}  // namespace

PipelineConfig PipelineConfig::FromProject(const Project& project) {
  nlohmann::json merged = nlohmann::json::object();
  std::map<std::string, std::string> recorded_by;  // key -> the stage that recorded it
  for (const auto& [stage, record] : project.stages()) {
    if (!record.options.is_object()) {
      throw Error(project.manifest_path(), "stages." + stage + ".options is not an object");
    }
    for (const auto& [key, recorded] : record.options.items()) {
      nlohmann::json value = recorded;
      for (const AddedOption& added : AddedOptions()) {
        if (key == added.parent && value.is_object() && !value.contains(added.key)) {
          value[added.key] = added.then;
        }
      }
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
