#include "ui/mesh_reader.h"

#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>

#include "core/error.h"
#include "io/ply.h"

namespace semap::ui {
namespace fs = std::filesystem;

namespace {

// Byte offsets of the fields the viewer reads within one fixed-size record.
struct Layout {
  size_t count = 0;
  size_t record = 0;                 ///< bytes per record (faces: with 3 indices)
  std::map<std::string, size_t> at;  ///< property name -> offset
  std::map<std::string, std::string> type;
  size_t list_at = 0;  ///< faces: offset of the list's count byte
  bool has_list = false;
};

size_t ScalarSize(const std::string& type) {
  static const std::map<std::string, size_t> kSizes = {
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  const auto it = kSizes.find(type);
  return it == kSizes.end() ? 0 : it->second;
}

bool IsType(const Layout& e, const std::string& name, std::initializer_list<const char*> types) {
  const auto it = e.type.find(name);
  if (it == e.type.end()) return false;
  for (const char* t : types) {
    if (it->second == t) return true;
  }
  return false;
}

// The vertex and face layouts when the header describes Semap's kind of PLY: binary little
// endian, only vertex and face elements, fixed-size properties but for one "uchar int
// vertex_indices" list. nullopt for anything else.
std::optional<std::pair<Layout, Layout>> FixedLayout(const std::string& bytes, size_t* body) {
  const size_t end = bytes.find("end_header");
  if (bytes.compare(0, 3, "ply") != 0 || end == std::string::npos) return std::nullopt;
  *body = bytes.find('\n', end);
  if (*body == std::string::npos) return std::nullopt;
  ++*body;
  std::istringstream in(bytes.substr(0, end));
  std::string line;
  Layout vertex, face;
  Layout* current = nullptr;
  bool little = false;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string keyword, a, b, c, d;
    words >> keyword >> a >> b >> c >> d;
    if (keyword == "format") {
      little = a == "binary_little_endian";
    } else if (keyword == "element") {
      current = a == "vertex" ? &vertex : a == "face" ? &face : nullptr;
      if (current == nullptr) return std::nullopt;
      std::istringstream count(b);
      if (!(count >> current->count)) return std::nullopt;
    } else if (keyword == "property") {
      if (current == nullptr) return std::nullopt;
      if (a == "list") {
        const bool indices = current == &face && !face.has_list && b == "uchar" &&
                             (c == "int" || c == "uint" || c == "int32" || c == "uint32") &&
                             (d == "vertex_indices" || d == "vertex_index");
        if (!indices) return std::nullopt;
        face.has_list = true;
        face.list_at = face.record;
        face.record += 1 + 3 * 4;
      } else {
        const size_t size = ScalarSize(a);
        if (size == 0) return std::nullopt;
        current->at[b] = current->record;
        current->type[b] = a;
        current->record += size;
      }
    }
  }
  const bool xyz = IsType(vertex, "x", {"float", "float32"}) &&
                   IsType(vertex, "y", {"float", "float32"}) &&
                   IsType(vertex, "z", {"float", "float32"});
  if (!little || !xyz || !face.has_list) return std::nullopt;
  return std::make_pair(vertex, face);
}

std::string ReadWhole(const fs::path& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw Error(path, fs::exists(path) ? "cannot open file for reading" : "file not found");
  std::string bytes(static_cast<size_t>(in.tellg()), '\0');
  in.seekg(0);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!in) throw Error(path, "read error");
  return bytes;
}

}  // namespace

ViewerMesh ReadViewerMesh(const fs::path& path) {
  const std::string bytes = ReadWhole(path);
  size_t body = 0;
  const auto layout = FixedLayout(bytes, &body);
  ViewerMesh out;
  if (!layout) {
    out.mesh = ReadPlyMesh(path);
    return out;
  }
  const auto& [vertex, face] = *layout;
  if (body + vertex.count * vertex.record + face.count * face.record != bytes.size()) {
    // Polygons, or a truncated file: the general reader says which.
    out.mesh = ReadPlyMesh(path);
    return out;
  }
  TriangleMesh& mesh = out.mesh;
  const char* v = bytes.data() + body;
  mesh.vertices.resize(vertex.count);
  const size_t x = vertex.at.at("x"), y = vertex.at.at("y"), z = vertex.at.at("z");
  const bool colors = IsType(vertex, "red", {"uchar", "uint8"}) &&
                      IsType(vertex, "green", {"uchar", "uint8"}) &&
                      IsType(vertex, "blue", {"uchar", "uint8"});
  const size_t red = colors ? vertex.at.at("red") : 0, green = colors ? vertex.at.at("green") : 0,
               blue = colors ? vertex.at.at("blue") : 0;
  if (colors) mesh.vertex_colors.resize(vertex.count);
  for (size_t i = 0; i < vertex.count; ++i, v += vertex.record) {
    std::memcpy(&mesh.vertices[i].x(), v + x, 4);
    std::memcpy(&mesh.vertices[i].y(), v + y, 4);
    std::memcpy(&mesh.vertices[i].z(), v + z, 4);
    if (colors) {
      mesh.vertex_colors[i] = {static_cast<uint8_t>(v[red]), static_cast<uint8_t>(v[green]),
                               static_cast<uint8_t>(v[blue])};
    }
  }
  const bool labels = IsType(face, "label", {"uchar", "uint8"});
  const bool quality = IsType(face, "quality", {"float", "float32"});
  const size_t label_at = labels ? face.at.at("label") : 0;
  const size_t quality_at = quality ? face.at.at("quality") : 0;
  mesh.faces.resize(face.count);
  if (labels) mesh.face_labels.resize(face.count);
  if (quality) out.face_confidence.resize(face.count);
  const int num_vertices = static_cast<int>(vertex.count);
  const char* f = v;
  for (size_t i = 0; i < face.count; ++i, f += face.record) {
    if (f[face.list_at] != 3) {  // a polygon: the record sizes above were wrong
      out = ViewerMesh();
      out.mesh = ReadPlyMesh(path);
      return out;
    }
    Eigen::Vector3i& indices = mesh.faces[i];
    std::memcpy(indices.data(), f + face.list_at + 1, 12);
    if (indices.minCoeff() < 0 || indices.maxCoeff() >= num_vertices) {
      throw Error(path,
                  "PLY face " + std::to_string(i) + " refers to a vertex that does not exist");
    }
    if (labels) mesh.face_labels[i] = static_cast<uint8_t>(f[label_at]);
    if (quality) std::memcpy(&out.face_confidence[i], f + quality_at, 4);
  }
  return out;
}

}  // namespace semap::ui
