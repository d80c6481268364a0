#include "core/label_set.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.h"
#include "core/resources.h"

namespace semap {
namespace {

using Json = nlohmann::json;

Json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(path, "cannot open file");
  try {
    return Json::parse(in);
  } catch (const Json::exception& e) {
    throw Error(path, std::string("not valid JSON: ") + e.what());
  }
}

Label ParseLabel(const Json& j, const std::filesystem::path& path) {
  Label label;
  try {
    const int id = j.at("id").get<int>();
    if (id < 0 || id > 255) throw Error(path, "label id " + std::to_string(id) + " not in 0..255");
    label.id = static_cast<uint8_t>(id);
    label.name = j.at("name").get<std::string>();
    const auto color = j.at("color").get<std::vector<int>>();
    if (color.size() != 3) throw Error(path, "label '" + label.name + "': color needs 3 values");
    for (int c = 0; c < 3; ++c) {
      if (color[c] < 0 || color[c] > 255) {
        throw Error(path, "label '" + label.name + "': color value out of 0..255");
      }
      label.color[c] = static_cast<uint8_t>(color[c]);
    }
    label.is_void = j.value("void", false);
    label.countable = j.value("countable", false);
  } catch (const Json::exception& e) {
    throw Error(path, std::string("malformed label entry: ") + e.what());
  }
  return label;
}

}  // namespace

LabelSet LabelSet::FromFile(const std::filesystem::path& path) {
  const Json j = ReadJson(path);
  LabelSet set;
  try {
    if (j.at("format").get<std::string>() != "semap-labelset") {
      throw Error(path, "not a semap label set (format must be \"semap-labelset\")");
    }
    if (j.at("version").get<int>() != 1) throw Error(path, "unsupported label set version");
    set.name_ = j.at("name").get<std::string>();
    std::set<std::string> names;
    std::set<Rgb> colors;
    for (const Json& entry : j.at("labels")) {
      Label label = ParseLabel(entry, path);
      if (!names.insert(label.name).second)
        throw Error(path, "duplicate label name '" + label.name + "'");
      if (!colors.insert(label.color).second) {
        throw Error(path, "label '" + label.name + "' repeats another label's colour");
      }
      if (label.is_void) {
        if (set.void_label_) throw Error(path, "more than one void label");
        set.void_label_ = label;
      } else {
        set.classes_.push_back(label);
      }
    }
  } catch (const Json::exception& e) {
    throw Error(path, std::string("malformed label set: ") + e.what());
  }
  std::sort(set.classes_.begin(), set.classes_.end(),
            [](const Label& a, const Label& b) { return a.id < b.id; });
  for (size_t i = 0; i < set.classes_.size(); ++i) {
    if (set.classes_[i].id != i) {
      throw Error(path, "class ids must be 0..N-1 without gaps; expected id " + std::to_string(i) +
                            " but found " + std::to_string(set.classes_[i].id));
    }
  }
  if (set.void_label_ && set.void_label_->id < set.classes_.size()) {
    throw Error(path, "the void label's id collides with a class id");
  }
  if (set.classes_.empty()) throw Error(path, "label set has no classes");
  return set;
}

bool LabelSet::Exists(const std::string& name) {
  const bool plain = !name.empty() && name.size() <= 64 &&
                     std::all_of(name.begin(), name.end(),
                                 [](unsigned char c) { return std::isalnum(c) != 0 || c == '_'; });
  return plain && std::filesystem::is_regular_file(ResourceDir() / "labels" / (name + ".json"));
}

LabelSet LabelSet::Load(const std::string& name) {
  if (!Exists(name)) {
    throw Error("unknown label set '" + name + "' (Semap's are the files in " +
                (ResourceDir() / "labels").string() + ")");
  }
  return FromFile(ResourceDir() / "labels" / (name + ".json"));
}

const Label& LabelSet::at(int id) const {
  if (IsClass(id)) return classes_[id];
  if (void_label_ && void_label_->id == id) return *void_label_;
  throw Error("label set '" + name_ + "' has no label with id " + std::to_string(id));
}

uint8_t LabelSet::void_id() const {
  if (!void_label_) throw Error("label set '" + name_ + "' has no void label");
  return void_label_->id;
}

std::optional<uint8_t> LabelSet::IdOf(const std::string& name) const {
  for (const Label& l : classes_) {
    if (l.name == name) return l.id;
  }
  if (void_label_ && void_label_->name == name) return void_label_->id;
  return std::nullopt;
}

uint8_t LabelSet::IdOfOrThrow(const std::string& name) const {
  if (auto id = IdOf(name)) return *id;
  throw Error("label set '" + name_ + "' has no class named '" + name + "'");
}

std::optional<uint8_t> LabelSet::IdOfColor(const Rgb& color) const {
  for (const Label& l : classes_) {
    if (l.color == color) return l.id;
  }
  if (void_label_ && void_label_->color == color) return void_label_->id;
  return std::nullopt;
}

LabelMapping LabelMapping::Load(const LabelSet& from, const LabelSet& to) {
  const auto path =
      ResourceDir() / "labels" / "mappings" / (from.name() + "_to_" + to.name() + ".json");
  if (!std::filesystem::exists(path)) {
    throw Error(path, "no mapping from label set '" + from.name() + "' to '" + to.name() + "'");
  }
  return FromFile(path, from, to);
}

LabelMapping LabelMapping::FromFile(const std::filesystem::path& path, const LabelSet& from,
                                    const LabelSet& to) {
  const Json j = ReadJson(path);
  LabelMapping mapping;
  const uint8_t target_void = to.has_void() ? to.void_id() : 255;
  mapping.table_.fill(target_void);
  try {
    if (j.at("from").get<std::string>() != from.name() ||
        j.at("to").get<std::string>() != to.name()) {
      throw Error(path, "mapping is not from '" + from.name() + "' to '" + to.name() + "'");
    }
    for (const auto& [source, target] : j.at("map").items()) {
      const auto source_id = from.IdOf(source);
      if (!source_id) throw Error(path, "source label set has no class '" + source + "'");
      if (target.is_null()) continue;  // explicitly void
      const auto target_id = to.IdOf(target.get<std::string>());
      if (!target_id) {
        throw Error(path, "target label set has no class '" + target.get<std::string>() + "'");
      }
      mapping.table_[*source_id] = *target_id;
    }
  } catch (const Json::exception& e) {
    throw Error(path, std::string("malformed label mapping: ") + e.what());
  }
  return mapping;
}

cv::Mat LabelMapping::Apply(const cv::Mat& labels) const {
  SEMAP_CHECK(labels.type() == CV_8UC1) << "label images are CV_8UC1";
  cv::Mat out(labels.size(), CV_8UC1);
  for (int r = 0; r < labels.rows; ++r) {
    const uint8_t* in = labels.ptr<uint8_t>(r);
    uint8_t* o = out.ptr<uint8_t>(r);
    for (int c = 0; c < labels.cols; ++c) o[c] = table_[in[c]];
  }
  return out;
}

}  // namespace semap
