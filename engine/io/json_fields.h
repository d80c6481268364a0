#pragma once
// Options as data: an options struct lists its fields once, and that one list gives both its
// JSON form (for cache keys, manifests and reports) and the checked reading of that form.
//
//   struct TileOptions {
//     enum class Shape { kSquare, kHex };
//     double side_m = 32;
//     Shape shape = Shape::kSquare;
//     template <class Self, class Visitor>
//     static void Fields(Self& self, Visitor& v) {
//       v("side_m", self.side_m);
//       v("shape", self.shape, kShapeNames);  // a json::Names<Shape> table
//     }
//   };
//   nlohmann::json j = json::Write(options);                   // every field
//   TileOptions o = json::Read<TileOptions>(j, "config.tile");  // checked
//
// Reading starts from the defaults and overwrites the keys present; a key the struct does not
// list, or a value of the wrong JSON type or out of its C++ type's range, is a semap::Error
// naming the key with its context ("manifest.json: stages.fusion.options.tsdf.voxel_m: ...").
// Floating-point infinities and NaN are written as the strings "inf", "-inf" and "nan". A field
// of type nlohmann::json holds a free-form object (a stage's options or summary): it must be an
// object, and is kept as it is.

#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/error.h"
#include "io/atomic_file.h"

namespace semap::json {

/// Whether `j` is an object whose `key` is `expected`; never a type_error for a value of another
/// type (nlohmann's value("format", "") throws one), so that a format or version check refuses a
/// hostile file instead of crashing on it.
inline bool Has(const nlohmann::json& j, const char* key, const nlohmann::json& expected) {
  return j.is_object() && j.contains(key) && j[key] == expected;
}

/// `j`'s string `key`, `fallback` when absent; an Error naming `where` and the key when it is
/// not a string.
inline std::string StringOr(const nlohmann::json& j, const char* key, const std::string& fallback,
                            const std::string& where) {
  if (!j.is_object() || !j.contains(key)) return fallback;
  if (!j[key].is_string()) throw Error(where + ": \"" + key + "\" must be a string");
  return j[key].get<std::string>();
}

/// The JSON in file `path`. Throws semap::Error naming it when it is missing, unreadable or not
/// JSON (a syntax error, or a number too large for any type).
inline nlohmann::json ReadFile(const std::filesystem::path& path) {
  const std::string bytes = ReadFileBytes(path);
  try {
    return nlohmann::json::parse(bytes);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for a number
    throw Error(path, std::string("not valid JSON: ") + e.what());
  }
}

/// The names of an enum's values, in a table the options struct owns.
template <class E>
struct Named {
  E value;
  const char* name;
};

template <class E, std::size_t N>
class Names {
 public:
  constexpr explicit Names(std::array<Named<E>, N> entries) : entries_(entries) {}
  const char* Name(E value) const {
    for (const Named<E>& e : entries_) {
      if (e.value == value) return e.name;
    }
    return "?";
  }
  /// The value named `name`, nullopt when none is.
  std::optional<E> Find(std::string_view name) const {
    for (const Named<E>& e : entries_) {
      if (name == e.name) return e.value;
    }
    return std::nullopt;
  }
  /// The value named `name`; throws semap::Error "<unknown> 'name' (a | b | c)" when none is.
  E Parse(std::string_view name, const std::string& unknown) const {
    if (const auto value = Find(name)) return *value;
    throw Error(unknown + " '" + std::string(name) + "' (" + Choices() + ")");
  }
  /// "a | b | c", for messages and help texts.
  std::string Choices() const {
    std::string text;
    for (const Named<E>& e : entries_) text += (text.empty() ? "" : " | ") + std::string(e.name);
    return text;
  }
  /// name -> value, e.g. for a command line's checked transformer.
  std::map<std::string, E> ToMap() const {
    std::map<std::string, E> map;
    for (const Named<E>& e : entries_) map.emplace(e.name, e.value);
    return map;
  }

 private:
  std::array<Named<E>, N> entries_;
};

class Writer;
class Reader;

/// A struct that lists its fields with a static Fields(self, visitor).
template <class T>
concept Described = requires(T& t, const T& c, Reader& r, Writer& w) {
  T::Fields(t, r);
  T::Fields(c, w);
};

namespace detail {

inline nlohmann::json Number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

template <class T>
nlohmann::json Encode(const T& value);

template <class T>
nlohmann::json EncodeValue(const T& value) {
  if constexpr (std::is_same_v<T, nlohmann::json> || std::is_integral_v<T>) {  // bool included
    return value;
  } else if constexpr (std::is_floating_point_v<T>) {
    return Number(static_cast<double>(value));
  } else if constexpr (std::is_same_v<T, std::string>) {
    return value;
  } else if constexpr (std::is_same_v<T, std::filesystem::path>) {
    return value.string();
  } else if constexpr (requires {
                         typename T::value_type;
                         value.has_value();
                       }) {
    return value ? Encode(*value) : nlohmann::json(nullptr);
  } else if constexpr (requires {
                         value.begin();
                         value.end();
                       }) {
    nlohmann::json array = nlohmann::json::array();
    for (const auto& item : value) array.push_back(Encode(item));
    return array;
  } else {
    static_assert(!sizeof(T*), "a field type json_fields.h cannot write");
    return {};
  }
}

}  // namespace detail

/// Collects the fields into a JSON object.
class Writer {
 public:
  template <class T>
  void operator()(const char* key, const T& value) {
    out[key] = detail::Encode(value);
  }
  template <class E, std::size_t N>
  void operator()(const char* key, const E& value, const Names<E, N>& names) {
    out[key] = names.Name(value);
  }
  nlohmann::json out = nlohmann::json::object();
};

/// The JSON object of a described struct: every field.
template <Described T>
nlohmann::json Write(const T& value) {
  Writer writer;
  T::Fields(value, writer);
  return writer.out;
}

namespace detail {
template <class T>
nlohmann::json Encode(const T& value) {
  if constexpr (Described<T>) {
    return Write(value);
  } else {
    return EncodeValue(value);
  }
}
}  // namespace detail

/// Reads the fields of one JSON object, checking types and ranges; Finish() (called by Read)
/// refuses keys that were not asked for.
class Reader {
 public:
  /// `context` names the object in messages, e.g. "manifest.json: stages.fusion.options".
  Reader(const nlohmann::json& object, std::string context)
      : object_(object), context_(std::move(context)) {
    if (!object_.is_object()) Fail(context_, "expected an object, got " + TypeName(object_));
  }

  template <class T>
  void operator()(const char* key, T& value) {
    known_.insert(key);
    const auto it = object_.find(key);
    if (it != object_.end()) Decode(*it, Where(key), value);
  }
  template <class E, std::size_t N>
  void operator()(const char* key, E& value, const Names<E, N>& names) {
    known_.insert(key);
    const auto it = object_.find(key);
    if (it == object_.end()) return;
    if (!it->is_string()) Fail(Where(key), "expected one of " + names.Choices());
    const auto found = names.Find(it->template get_ref<const std::string&>());
    if (!found) {
      Fail(Where(key),
           "\"" + it->template get<std::string>() + "\" is not one of " + names.Choices());
    }
    value = *found;
  }

  /// Throws semap::Error naming the first key of the object that no field asked for.
  void Finish() const {
    for (const auto& [key, value] : object_.items()) {
      if (!known_.contains(key)) {
        std::string list;
        for (const std::string& k : known_) list += (list.empty() ? "" : ", ") + k;
        Fail(Where(key.c_str()), "unknown key (known keys: " + list + ")");
      }
    }
  }

  /// A JSON value's type in words: "a string", "an array"...
  static std::string TypeName(const nlohmann::json& j) {
    switch (j.type()) {
      case nlohmann::json::value_t::null:
        return "null";
      case nlohmann::json::value_t::object:
        return "an object";
      case nlohmann::json::value_t::array:
        return "an array";
      case nlohmann::json::value_t::string:
        return "a string";
      case nlohmann::json::value_t::boolean:
        return "a boolean";
      default:
        return "a number";
    }
  }

 private:
  [[noreturn]] static void Fail(const std::string& where, const std::string& problem) {
    throw Error(where + ": " + problem);
  }
  std::string Where(const char* key) const { return context_ + "." + key; }

  template <class T>
  static void Decode(const nlohmann::json& j, const std::string& where, T& value) {
    if constexpr (std::is_same_v<T, nlohmann::json>) {
      if (!j.is_object()) Fail(where, "expected an object, got " + TypeName(j));
      value = j;
    } else if constexpr (std::is_same_v<T, bool>) {
      if (!j.is_boolean()) Fail(where, "expected true or false, got " + TypeName(j));
      value = j.get<bool>();
    } else if constexpr (std::is_integral_v<T>) {
      if (!j.is_number_integer()) Fail(where, "expected a whole number, got " + TypeName(j));
      if (j.is_number_unsigned()) {
        const auto v = j.get<std::uint64_t>();
        if (v > static_cast<std::uint64_t>(std::numeric_limits<T>::max())) {
          Fail(where, std::to_string(v) + " is out of range");
        }
        value = static_cast<T>(v);
      } else {
        const auto v = j.get<std::int64_t>();
        if (v < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
            (v > 0 && static_cast<std::uint64_t>(v) >
                          static_cast<std::uint64_t>(std::numeric_limits<T>::max()))) {
          Fail(where, std::to_string(v) + " is out of range");
        }
        value = static_cast<T>(v);
      }
    } else if constexpr (std::is_floating_point_v<T>) {
      if (j.is_string()) {
        const auto& s = j.get_ref<const std::string&>();
        if (s == "inf") {
          value = std::numeric_limits<T>::infinity();
        } else if (s == "-inf") {
          value = -std::numeric_limits<T>::infinity();
        } else if (s == "nan") {
          value = std::numeric_limits<T>::quiet_NaN();
        } else {
          Fail(where, "expected a number, got \"" + s + "\"");
        }
      } else if (j.is_number()) {
        value = static_cast<T>(j.get<double>());
      } else {
        Fail(where, "expected a number, got " + TypeName(j));
      }
    } else if constexpr (std::is_same_v<T, std::string> ||
                         std::is_same_v<T, std::filesystem::path>) {
      if (!j.is_string()) Fail(where, "expected a string, got " + TypeName(j));
      value = j.get<std::string>();
    } else if constexpr (requires {
                           typename T::value_type;
                           value.has_value();
                           value.reset();
                         }) {
      if (j.is_null()) {
        value.reset();
      } else {
        typename T::value_type v{};
        Decode(j, where, v);
        value = std::move(v);
      }
    } else if constexpr (requires { value.push_back(typename T::value_type{}); }) {
      if (!j.is_array()) Fail(where, "expected an array, got " + TypeName(j));
      T items;
      for (std::size_t i = 0; i < j.size(); ++i) {
        typename T::value_type item{};
        Decode(j[i], where + "[" + std::to_string(i) + "]", item);
        items.push_back(std::move(item));
      }
      value = std::move(items);
    } else {
      static_assert(Described<T>, "a field type json_fields.h cannot read");
      Reader nested(j, where);
      T::Fields(value, nested);
      nested.Finish();
    }
  }

  const nlohmann::json& object_;
  std::string context_;
  std::set<std::string> known_;
};

/// Reads `object` over `defaults`: every key must be one of T's fields, of its type.
template <Described T>
T Read(const nlohmann::json& object, const std::string& context, T defaults = T{}) {
  Reader reader(object, context);
  T::Fields(defaults, reader);
  reader.Finish();
  return defaults;
}

}  // namespace semap::json
