#include "io/scene_edits.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <set>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/json_fields.h"

namespace semap {
namespace {

constexpr const char* kFormat = "semap-scene-edits";
constexpr int kVersion = 1;

struct OpName {
  SceneEdit::Op op;
  const char* name;
};
constexpr OpName kOps[] = {{SceneEdit::Op::kMove, "move"},
                           {SceneEdit::Op::kDelete, "delete"},
                           {SceneEdit::Op::kDuplicate, "duplicate"},
                           {SceneEdit::Op::kInsert, "insert"}};

const char* NameOf(SceneEdit::Op op) {
  for (const OpName& o : kOps) {
    if (o.op == op) return o.name;
  }
  return "?";
}

double Number(const nlohmann::json& j, const char* key, const std::string& where) {
  const nlohmann::json& v = j.at(key);
  if (!v.is_number()) throw Error(where + ": \"" + key + "\" must be a number, got " + v.dump());
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw Error(where + ": \"" + key + "\" must be finite");
  return x;
}

Eigen::Vector3d Vector(const nlohmann::json& j, const char* key, const std::string& where) {
  const nlohmann::json& v = j.at(key);
  if (!v.is_array() || v.size() != 3) {
    throw Error(where + ": \"" + key + "\" must be [x, y, z], got " + v.dump());
  }
  Eigen::Vector3d out;
  for (int k = 0; k < 3; ++k) {
    if (!v[k].is_number() || !std::isfinite(v[k].get<double>())) {
      throw Error(where + ": \"" + key + "\" must hold three finite numbers, got " + v.dump());
    }
    out[k] = v[k].get<double>();
  }
  return out;
}

}  // namespace

nlohmann::json SceneEdit::ToJson() const {
  const auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json{v.x(), v.y(), v.z()}; };
  nlohmann::json j = {{"op", NameOf(op)}};
  switch (op) {
    case Op::kMove:
    case Op::kDuplicate:
      j["instance"] = instance;
      j["translate"] = vec(translate);
      j["rotate_deg"] = rotate_deg;
      break;
    case Op::kDelete:
      j["instance"] = instance;
      break;
    case Op::kInsert:
      j["model"] = model;
      j["color"] = vec(color);
      j["position"] = vec(position);
      j["yaw_deg"] = yaw_deg;
      break;
  }
  return j;
}

SceneEdit SceneEdit::FromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw Error(where + ": an edit must be an object, got " + j.dump());
  if (!j.contains("op") || !j["op"].is_string()) throw Error(where + ": no \"op\"");
  SceneEdit edit;
  const std::string name = j["op"].get<std::string>();
  const auto* known = std::find_if(std::begin(kOps), std::end(kOps),
                                   [&](const OpName& o) { return name == o.name; });
  if (known == std::end(kOps)) {
    throw Error(where + ": unknown op \"" + name + "\" (move, delete, duplicate, insert)");
  }
  edit.op = known->op;
  std::set<std::string> allowed = {"op"};
  if (edit.op == Op::kInsert) {
    allowed.insert({"model", "color", "position", "yaw_deg"});
  } else {
    allowed.insert("instance");
    if (edit.op != Op::kDelete) allowed.insert({"translate", "rotate_deg"});
  }
  for (const auto& [key, value] : j.items()) {
    if (!allowed.count(key)) throw Error(where + ": \"" + key + "\" is not a key of " + name);
  }
  if (edit.op == Op::kInsert) {
    if (!j.contains("model") || !j["model"].is_string()) {
      throw Error(where + ": insert needs \"model\" (a name)");
    }
    edit.model = j["model"].get<std::string>();
    if (!j.contains("position")) throw Error(where + ": insert needs \"position\"");
    edit.position = Vector(j, "position", where);
    if (j.contains("color")) edit.color = Vector(j, "color", where);
    if (j.contains("yaw_deg")) edit.yaw_deg = Number(j, "yaw_deg", where);
    return edit;
  }
  if (!j.contains("instance")) throw Error(where + ": " + name + " needs \"instance\"");
  const double id = Number(j, "instance", where);
  if (id < 1 || id > 65535 || id != std::floor(id)) {
    throw Error(where + ": \"instance\" must be an id in 1..65535, got " + j["instance"].dump());
  }
  edit.instance = static_cast<uint32_t>(id);
  if (j.contains("translate")) edit.translate = Vector(j, "translate", where);
  if (j.contains("rotate_deg")) edit.rotate_deg = Number(j, "rotate_deg", where);
  return edit;
}

nlohmann::json SceneEdits::ToJson() const {
  nlohmann::json list = nlohmann::json::array();
  for (const SceneEdit& e : edits) list.push_back(e.ToJson());
  return {{"format", kFormat}, {"version", kVersion}, {"edits", list}};
}

SceneEdits SceneEdits::FromJson(const nlohmann::json& j, const std::string& where) {
  if (!json::Has(j, "format", kFormat)) {
    throw Error(where + ": not a scene edit list (\"format\": \"" + kFormat + "\")");
  }
  if (!json::Has(j, "version", kVersion)) {
    throw Error(where + ": version " + j.value("version", nlohmann::json()).dump() +
                ", this Semap reads version " + std::to_string(kVersion));
  }
  if (!j.contains("edits") || !j["edits"].is_array()) throw Error(where + ": no \"edits\" list");
  for (const auto& [key, value] : j.items()) {
    if (key != "format" && key != "version" && key != "edits") {
      throw Error(where + ": \"" + key + "\" is not a key of an edit list");
    }
  }
  SceneEdits out;
  for (size_t i = 0; i < j["edits"].size(); ++i) {
    out.edits.push_back(SceneEdit::FromJson(j["edits"][i], where + ": edit " + std::to_string(i)));
  }
  return out;
}

SceneEdits SceneEdits::Load(const std::filesystem::path& path) {
  return FromJson(json::ReadFile(path), path.string());
}

Eigen::Matrix3d SceneEditYaw(double degrees) {
  return Eigen::AngleAxisd(degrees * M_PI / 180, -Eigen::Vector3d::UnitY()).toRotationMatrix();
}

}  // namespace semap
