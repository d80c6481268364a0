#include "io/ply.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string_view>
#include <type_traits>

#include "core/error.h"
#include "io/atomic_file.h"

namespace semap {
namespace {

enum class Format { kAscii, kBinaryLittle, kBinaryBig };

enum class Type { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

struct Property {
  std::string name;
  Type type = Type::kFloat32;
  bool is_list = false;
  Type count_type = Type::kUint8;
};

struct Element {
  std::string name;
  size_t count = 0;
  std::vector<Property> properties;
  int IndexOf(std::string_view property) const {
    for (size_t i = 0; i < properties.size(); ++i) {
      if (properties[i].name == property) return static_cast<int>(i);
    }
    return -1;
  }
};

size_t SizeOf(Type t) {
  switch (t) {
    case Type::kInt8:
    case Type::kUint8:
      return 1;
    case Type::kInt16:
    case Type::kUint16:
      return 2;
    case Type::kInt32:
    case Type::kUint32:
    case Type::kFloat32:
      return 4;
    case Type::kFloat64:
      return 8;
  }
  return 0;
}

bool ParseType(const std::string& s, Type* t) {
  static const std::pair<const char*, Type> kNames[] = {
      {"char", Type::kInt8},      {"int8", Type::kInt8},       {"uchar", Type::kUint8},
      {"uint8", Type::kUint8},    {"short", Type::kInt16},     {"int16", Type::kInt16},
      {"ushort", Type::kUint16},  {"uint16", Type::kUint16},   {"int", Type::kInt32},
      {"int32", Type::kInt32},    {"uint", Type::kUint32},     {"uint32", Type::kUint32},
      {"float", Type::kFloat32},  {"float32", Type::kFloat32}, {"double", Type::kFloat64},
      {"float64", Type::kFloat64}};
  for (const auto& [name, type] : kNames) {
    if (s == name) {
      *t = type;
      return true;
    }
  }
  return false;
}

template <typename T>
double Load(const char* raw) {
  T v;
  std::memcpy(&v, raw, sizeof(T));
  return static_cast<double>(v);
}

// One value of `type` from bytes in native order.
double Decode(Type type, const char* raw) {
  switch (type) {
    case Type::kInt8:
      return Load<int8_t>(raw);
    case Type::kUint8:
      return Load<uint8_t>(raw);
    case Type::kInt16:
      return Load<int16_t>(raw);
    case Type::kUint16:
      return Load<uint16_t>(raw);
    case Type::kInt32:
      return Load<int32_t>(raw);
    case Type::kUint32:
      return Load<uint32_t>(raw);
    case Type::kFloat32:
      return Load<float>(raw);
    case Type::kFloat64:
      return Load<double>(raw);
  }
  return 0;
}

// Reads values of the body one by one in the file's encoding.
class BodyReader {
 public:
  BodyReader(const std::string& bytes, size_t offset, Format format,
             const std::filesystem::path& path)
      : bytes_(bytes), pos_(offset), format_(format), path_(path) {
    if (format_ == Format::kAscii) ascii_.str(bytes_.substr(offset));
  }

  double Read(Type type) {
    if (format_ == Format::kAscii) {
      double v = 0;
      if (!(ascii_ >> v)) throw Error(path_, "truncated or malformed ASCII PLY body");
      return v;
    }
    const size_t n = SizeOf(type);
    if (pos_ + n > bytes_.size()) throw Error(path_, "truncated PLY: data ends early");
    char raw[8];
    std::memcpy(raw, bytes_.data() + pos_, n);
    pos_ += n;
    const bool little = format_ == Format::kBinaryLittle;
    if (little != (std::endian::native == std::endian::little)) {
      for (size_t i = 0; i < n / 2; ++i) std::swap(raw[i], raw[n - 1 - i]);
    }
    return Decode(type, raw);
  }

 private:
  const std::string& bytes_;
  size_t pos_;
  Format format_;
  const std::filesystem::path& path_;
  std::istringstream ascii_;
};

struct Header {
  Format format = Format::kBinaryLittle;
  std::vector<Element> elements;
  size_t body_offset = 0;
};

Header ParseHeader(const std::string& bytes, const std::filesystem::path& path) {
  if (bytes.compare(0, 3, "ply") != 0) throw Error(path, "not a PLY file (missing 'ply' magic)");
  const size_t end = bytes.find("end_header");
  if (end == std::string::npos) throw Error(path, "PLY header has no end_header line");
  Header header;
  header.body_offset = bytes.find('\n', end);
  if (header.body_offset == std::string::npos) throw Error(path, "PLY header is not terminated");
  ++header.body_offset;
  std::istringstream in(bytes.substr(0, end));
  std::string line;
  bool have_format = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "format") {
      std::string f;
      words >> f;
      if (f == "ascii")
        header.format = Format::kAscii;
      else if (f == "binary_little_endian")
        header.format = Format::kBinaryLittle;
      else if (f == "binary_big_endian")
        header.format = Format::kBinaryBig;
      else
        throw Error(path, "unknown PLY format '" + f + "'");
      have_format = true;
    } else if (keyword == "element") {
      // "element NAME COUNT" and nothing else: a count like "156\x10" or "6abc" is garbage,
      // not 156 or 6.
      Element e;
      std::string count, rest;
      words >> e.name >> count;
      const bool digits = !count.empty() && count.size() <= 19 &&
                          std::all_of(count.begin(), count.end(),
                                      [](unsigned char c) { return std::isdigit(c) != 0; });
      if (!digits || (words >> rest)) {
        throw Error(path, "PLY element '" + e.name + "' has no valid count in '" + line + "'");
      }
      e.count = static_cast<size_t>(std::stoull(count));  // 19 digits fit in 64 bits
      header.elements.push_back(e);
    } else if (keyword == "property") {
      if (header.elements.empty()) throw Error(path, "PLY property before any element");
      Property p;
      std::string type;
      words >> type;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type >> p.name;
        p.is_list = true;
        if (!ParseType(count_type, &p.count_type) || !ParseType(item_type, &p.type)) {
          throw Error(path, "unknown PLY list type in '" + line + "'");
        }
      } else {
        words >> p.name;
        if (!ParseType(type, &p.type)) throw Error(path, "unknown PLY type '" + type + "'");
      }
      if (p.name.empty()) throw Error(path, "PLY property without a name: '" + line + "'");
      header.elements.back().properties.push_back(p);
    }
  }
  if (!have_format) throw Error(path, "PLY header has no format line");
  // Each record takes at least its scalars and list counts (binary) or one character and a
  // separator per value (ASCII): counts the bytes cannot hold are refused before any loop.
  const size_t body = bytes.size() - header.body_offset;
  size_t needed = 0;
  for (const Element& e : header.elements) {
    size_t least = 0;
    for (const Property& p : e.properties) {
      least += header.format == Format::kAscii ? 2 : SizeOf(p.is_list ? p.count_type : p.type);
    }
    if (e.count > 0 && least == 0) {
      throw Error(path, "PLY element '" + e.name + "' has " + std::to_string(e.count) +
                            " records but no properties");
    }
    if (least > 0 && e.count > (body - std::min(body, needed)) / least) {
      throw Error(path, "PLY element '" + e.name + "' claims " + std::to_string(e.count) +
                            " records, more than the file's " + std::to_string(body) +
                            " body bytes can hold (truncated?)");
    }
    needed += e.count * least;
  }
  return header;
}

// Semap's own PLYs are binary little endian with scalar properties and triangles as a
// three-item list, so all records of an element have one size and every field sits at a known
// offset. Reading the fields there instead of decoding the body value by value takes 0.27-0.29 s
// instead of 0.33-0.42 s for the demo's 1.3M-face mesh (docs/viewer.md).
struct FixedRecords {
  std::vector<size_t> start;                 ///< per element: offset of its first record
  std::vector<size_t> size;                  ///< per element: bytes per record
  std::vector<std::vector<size_t>> offsets;  ///< per element and property: offset in a record
};

// The fixed layout when `header` describes such a file, the body has exactly its size and every
// list has three items; nullopt for other PLYs, polygons or truncated files, which the value by
// value reader handles or reports.
std::optional<FixedRecords> FixedLayout(const Header& header, const std::string& bytes) {
  if (header.format != Format::kBinaryLittle || std::endian::native != std::endian::little) {
    return std::nullopt;
  }
  FixedRecords layout;
  size_t at = header.body_offset;
  for (const Element& e : header.elements) {
    std::vector<size_t> offsets;
    size_t size = 0;
    for (const Property& p : e.properties) {
      if (p.is_list && p.count_type != Type::kUint8) return std::nullopt;
      offsets.push_back(size);
      size += p.is_list ? 1 + 3 * SizeOf(p.type) : SizeOf(p.type);
    }
    if (size != 0 && e.count > (bytes.size() - at) / size) return std::nullopt;
    layout.start.push_back(at);
    layout.size.push_back(size);
    layout.offsets.push_back(std::move(offsets));
    at += e.count * size;
  }
  if (at != bytes.size()) return std::nullopt;
  for (size_t i = 0; i < header.elements.size(); ++i) {
    const Element& e = header.elements[i];
    for (size_t p = 0; p < e.properties.size(); ++p) {
      if (!e.properties[p].is_list) continue;
      const char* count = bytes.data() + layout.start[i] + layout.offsets[i][p];
      for (size_t n = 0; n < e.count; ++n, count += layout.size[i]) {
        if (*count != 3) return std::nullopt;
      }
    }
  }
  return layout;
}

// Where an element's fields are among its properties; -1 when absent.
struct Fields {
  Fields(const Element& e, const std::filesystem::path& path)
      : x(e.IndexOf("x")),
        y(e.IndexOf("y")),
        z(e.IndexOf("z")),
        red(e.IndexOf("red")),
        green(e.IndexOf("green")),
        blue(e.IndexOf("blue")),
        label(e.IndexOf("label")),
        indices(e.IndexOf("vertex_indices") >= 0 ? e.IndexOf("vertex_indices")
                                                 : e.IndexOf("vertex_index")),
        instance(e.IndexOf("instance")),
        quality(e.IndexOf("quality")),
        is_vertex(e.name == "vertex"),
        is_face(e.name == "face"),
        colors(is_vertex && red >= 0 && green >= 0 && blue >= 0) {
    if (is_vertex && (x < 0 || y < 0 || z < 0)) {
      throw Error(path, "PLY vertex element lacks x, y or z");
    }
    if (is_face && indices < 0) throw Error(path, "PLY face element lacks vertex_indices");
    for (const int scalar : {x, y, z, red, green, blue, label, instance, quality}) {
      if (scalar >= 0 && e.properties[scalar].is_list) {
        throw Error(path, "PLY property '" + e.properties[scalar].name + "' of element '" + e.name +
                              "' is a list; a scalar is expected");
      }
    }
    if (indices >= 0 && !e.properties[indices].is_list) {
      throw Error(path, "PLY property 'vertex_indices' must be a list");
    }
  }
  int x, y, z, red, green, blue, label, indices, instance, quality;
  bool is_vertex, is_face, colors;
};

// A value read as double, converted to its field's type. A value the type cannot hold is an
// error naming the field: the conversion itself would be undefined (a float vertex index of
// 4e9, a colour of 300 in an int property, a double coordinate of 1e300). Non-finite floats
// pass, for the reader's own check of the vertices.
template <class T>
T Narrow(double v, const std::filesystem::path& path, const char* field) {
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(v)) return static_cast<T>(v);
  }
  if (!(v >= static_cast<double>(std::numeric_limits<T>::lowest()) &&
        v <= static_cast<double>(std::numeric_limits<T>::max()))) {
    throw Error(path, std::string("PLY ") + field + " value " + std::to_string(v) +
                          " does not fit its field");
  }
  return static_cast<T>(v);
}

// The value-by-value reader, for any PLY.
void ReadValues(const std::string& bytes, const Header& header, const std::filesystem::path& path,
                TriangleMesh* mesh, std::vector<uint8_t>* labels) {
  BodyReader body(bytes, header.body_offset, header.format, path);
  for (const Element& e : header.elements) {
    const Fields f(e, path);
    std::vector<double> values(e.properties.size());
    std::vector<int> polygon;
    for (size_t n = 0; n < e.count; ++n) {
      polygon.clear();
      for (size_t p = 0; p < e.properties.size(); ++p) {
        const Property& prop = e.properties[p];
        if (!prop.is_list) {
          values[p] = body.Read(prop.type);
          continue;
        }
        const double count = body.Read(prop.count_type);
        if (!(count >= 0 && count <= 1 << 20)) {  // NaN too: a float count was cast undefined
          throw Error(path, "PLY list with invalid length");
        }
        for (int k = 0; k < static_cast<int>(count); ++k) {
          const double v = body.Read(prop.type);
          if (static_cast<int>(p) == f.indices)
            polygon.push_back(Narrow<int>(v, path, "vertex index"));
        }
      }
      if (f.is_vertex) {
        mesh->vertices.emplace_back(Narrow<float>(values[f.x], path, "coordinate"),
                                    Narrow<float>(values[f.y], path, "coordinate"),
                                    Narrow<float>(values[f.z], path, "coordinate"));
        if (f.colors) {
          mesh->vertex_colors.push_back({Narrow<uint8_t>(values[f.red], path, "colour"),
                                         Narrow<uint8_t>(values[f.green], path, "colour"),
                                         Narrow<uint8_t>(values[f.blue], path, "colour")});
        }
        if (labels != nullptr && f.label >= 0) {
          labels->push_back(Narrow<uint8_t>(values[f.label], path, "label"));
        }
      } else if (f.is_face) {
        if (polygon.size() < 3) throw Error(path, "PLY face with fewer than 3 vertices");
        for (size_t k = 1; k + 1 < polygon.size(); ++k) {  // fan triangulation
          mesh->faces.emplace_back(polygon[0], polygon[k], polygon[k + 1]);
          if (f.label >= 0)
            mesh->face_labels.push_back(Narrow<uint8_t>(values[f.label], path, "label"));
          if (f.instance >= 0) {
            mesh->face_instances.push_back(Narrow<uint32_t>(values[f.instance], path, "instance"));
          }
          if (f.quality >= 0) {
            mesh->face_quality.push_back(Narrow<float>(values[f.quality], path, "quality"));
          }
        }
      }
    }
  }
}

// The fixed-record reader: only the fields wanted, each at its offset, into arrays sized once.
// Values convert as in ReadValues (through double), so both readers give the same mesh.
void ReadFixedRecords(const std::string& bytes, const Header& header, const FixedRecords& layout,
                      const std::filesystem::path& path, TriangleMesh* mesh,
                      std::vector<uint8_t>* labels) {
  for (size_t ei = 0; ei < header.elements.size(); ++ei) {
    const Element& e = header.elements[ei];
    const Fields f(e, path);
    const char* record = bytes.data() + layout.start[ei];
    const size_t size = layout.size[ei];
    const auto get = [&](const char* r, int p) {
      return Decode(e.properties[p].type, r + layout.offsets[ei][p]);
    };
    if (f.is_vertex) {
      const size_t first = mesh->vertices.size();
      mesh->vertices.resize(first + e.count);
      if (f.colors) mesh->vertex_colors.resize(first + e.count);
      const bool with_labels = labels != nullptr && f.label >= 0;
      if (with_labels) labels->resize(labels->size() + e.count);
      uint8_t* label = with_labels ? labels->data() + labels->size() - e.count : nullptr;
      for (size_t n = 0; n < e.count; ++n, record += size) {
        mesh->vertices[first + n] = {Narrow<float>(get(record, f.x), path, "coordinate"),
                                     Narrow<float>(get(record, f.y), path, "coordinate"),
                                     Narrow<float>(get(record, f.z), path, "coordinate")};
        if (f.colors) {
          mesh->vertex_colors[first + n] = {Narrow<uint8_t>(get(record, f.red), path, "colour"),
                                            Narrow<uint8_t>(get(record, f.green), path, "colour"),
                                            Narrow<uint8_t>(get(record, f.blue), path, "colour")};
        }
        if (with_labels) label[n] = Narrow<uint8_t>(get(record, f.label), path, "label");
      }
    } else if (f.is_face) {
      const size_t first = mesh->faces.size();
      mesh->faces.resize(first + e.count);
      if (f.label >= 0) mesh->face_labels.resize(first + e.count);
      if (f.instance >= 0) mesh->face_instances.resize(first + e.count);
      if (f.quality >= 0) mesh->face_quality.resize(first + e.count);
      const Type index_type = e.properties[f.indices].type;
      const size_t index_size = SizeOf(index_type);
      for (size_t n = 0; n < e.count; ++n, record += size) {
        const char* indices = record + layout.offsets[ei][f.indices] + 1;  // past the count
        for (int k = 0; k < 3; ++k) {
          mesh->faces[first + n][k] =
              Narrow<int>(Decode(index_type, indices + k * index_size), path, "vertex index");
        }
        if (f.label >= 0)
          mesh->face_labels[first + n] = Narrow<uint8_t>(get(record, f.label), path, "label");
        if (f.instance >= 0) {
          mesh->face_instances[first + n] =
              Narrow<uint32_t>(get(record, f.instance), path, "instance");
        }
        if (f.quality >= 0) {
          mesh->face_quality[first + n] = Narrow<float>(get(record, f.quality), path, "quality");
        }
      }
    }
  }
}

void ReadPly(const std::filesystem::path& path, TriangleMesh* mesh, std::vector<uint8_t>* labels) {
  const std::string bytes = ReadFileBytes(path);
  const Header header = ParseHeader(bytes, path);
  if (const std::optional<FixedRecords> layout = FixedLayout(header, bytes)) {
    ReadFixedRecords(bytes, header, *layout, path, mesh, labels);
  } else {
    ReadValues(bytes, header, path, mesh, labels);
  }
  for (size_t v = 0; v < mesh->vertices.size(); ++v) {
    if (!mesh->vertices[v].allFinite()) {
      throw Error(path, "PLY vertex " + std::to_string(v) + " is not finite (NaN or inf)");
    }
  }
  const int num_vertices = static_cast<int>(mesh->vertices.size());
  for (size_t f = 0; f < mesh->faces.size(); ++f) {
    const auto& face = mesh->faces[f];
    if (face.minCoeff() < 0 || face.maxCoeff() >= num_vertices) {
      throw Error(path,
                  "PLY face " + std::to_string(f) + " refers to a vertex that does not exist");
    }
  }
}

template <typename T>
void Put(std::ostream& out, T value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

void CheckSizes(const std::filesystem::path& path, size_t expected, size_t actual,
                const char* what) {
  if (actual != 0 && actual != expected) {
    throw Error(path, std::string("cannot write PLY: ") + what + " count " +
                          std::to_string(actual) + " does not match " + std::to_string(expected));
  }
}

void WriteMeshHeader(std::ostream& out, size_t vertices, size_t faces, bool colors, bool labels,
                     bool instances, bool quality) {
  out << "ply\nformat binary_little_endian 1.0\ncomment written by Semap\n"
      << "element vertex " << vertices << "\n"
      << "property float x\nproperty float y\nproperty float z\n";
  if (colors) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out << "element face " << faces << "\n"
      << "property list uchar int vertex_indices\n";
  if (labels) out << "property uchar label\n";
  if (instances) out << "property uint instance\n";
  if (quality) out << "property float quality\n";
  out << "end_header\n";
}

void PutVertex(std::ostream& out, const Eigen::Vector3f& position, const uint8_t* rgb) {
  out.write(reinterpret_cast<const char*>(position.data()), 3 * sizeof(float));
  if (rgb != nullptr) out.write(reinterpret_cast<const char*>(rgb), 3);
}

void PutFace(std::ostream& out, const Eigen::Vector3i& face) {
  Put<uint8_t>(out, 3);
  out.write(reinterpret_cast<const char*>(face.data()), 3 * sizeof(int));
}

}  // namespace

void WritePly(const std::filesystem::path& path, const TriangleMesh& mesh) {
  static_assert(std::endian::native == std::endian::little, "PLY writer assumes little endian");
  CheckSizes(path, mesh.vertices.size(), mesh.vertex_colors.size(), "vertex colour");
  CheckSizes(path, mesh.faces.size(), mesh.face_labels.size(), "face label");
  CheckSizes(path, mesh.faces.size(), mesh.face_instances.size(), "face instance");
  CheckSizes(path, mesh.faces.size(), mesh.face_quality.size(), "face quality");
  const bool colors = !mesh.vertex_colors.empty();
  const bool labels = !mesh.face_labels.empty();
  const bool instances = !mesh.face_instances.empty();
  const bool quality = !mesh.face_quality.empty();
  WriteFileAtomically(path, [&](std::ostream& out) {
    WriteMeshHeader(out, mesh.vertices.size(), mesh.faces.size(), colors, labels, instances,
                    quality);
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
      PutVertex(out, mesh.vertices[i], colors ? mesh.vertex_colors[i].data() : nullptr);
    }
    for (size_t f = 0; f < mesh.faces.size(); ++f) {
      PutFace(out, mesh.faces[f]);
      if (labels) Put<uint8_t>(out, mesh.face_labels[f]);
      if (instances) Put<uint32_t>(out, mesh.face_instances[f]);
      if (quality) Put<float>(out, mesh.face_quality[f]);
    }
  });
}

// A temporary body file that is never committed: AtomicFile removes it on destruction.
struct PlyMeshStream::Body {
  explicit Body(const std::filesystem::path& target)
      : file(target), out(file.temp_path(), std::ios::binary | std::ios::trunc) {
    if (!out) throw Error(target, "cannot create file (is the folder writable?)");
  }
  AtomicFile file;
  std::ofstream out;
};

PlyMeshStream::PlyMeshStream(std::filesystem::path path)
    : path_(std::move(path)),
      vertices_(std::make_unique<Body>(path_.string() + ".vertices")),
      faces_(std::make_unique<Body>(path_.string() + ".faces")) {}

PlyMeshStream::~PlyMeshStream() = default;

int PlyMeshStream::AddVertex(const Eigen::Vector3f& position, const std::array<uint8_t, 3>& rgb) {
  PutVertex(vertices_->out, position, rgb.data());
  return static_cast<int>(num_vertices_++);
}

void PlyMeshStream::AddFace(const Eigen::Vector3i& face) {
  SEMAP_CHECK(face.minCoeff() >= 0 && static_cast<size_t>(face.maxCoeff()) < num_vertices_);
  PutFace(faces_->out, face);
  ++num_faces_;
}

void PlyMeshStream::Commit() {
  for (Body* body : {vertices_.get(), faces_.get()}) {
    body->out.close();
    if (!body->out) throw Error(path_, "write failed (disk full?)");
  }
  WriteFileAtomically(path_, [&](std::ostream& out) {
    WriteMeshHeader(out, num_vertices_, num_faces_, true, false, false, false);
    for (Body* body : {vertices_.get(), faces_.get()}) {
      std::ifstream in(body->file.temp_path(), std::ios::binary);
      // Inserting an empty buffer sets failbit: an empty mesh was reported as a full disk.
      if (in.peek() != std::ifstream::traits_type::eof()) out << in.rdbuf();
    }
  });
}

void WritePly(const std::filesystem::path& path, const PointCloud& cloud) {
  CheckSizes(path, cloud.points.size(), cloud.colors.size(), "point colour");
  CheckSizes(path, cloud.points.size(), cloud.labels.size(), "point label");
  const bool colors = !cloud.colors.empty();
  const bool labels = !cloud.labels.empty();
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\ncomment written by Semap\n"
        << "element vertex " << cloud.points.size() << "\n"
        << "property float x\nproperty float y\nproperty float z\n";
    if (colors) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    if (labels) out << "property uchar label\n";
    out << "end_header\n";
    for (size_t i = 0; i < cloud.points.size(); ++i) {
      PutVertex(out, cloud.points[i], colors ? cloud.colors[i].data() : nullptr);
      if (labels) Put<uint8_t>(out, cloud.labels[i]);
    }
  });
}

TriangleMesh ReadPlyMesh(const std::filesystem::path& path) {
  TriangleMesh mesh;
  ReadPly(path, &mesh, nullptr);
  return mesh;
}

PointCloud ReadPlyPointCloud(const std::filesystem::path& path) {
  TriangleMesh mesh;
  PointCloud cloud;
  ReadPly(path, &mesh, &cloud.labels);
  cloud.points = std::move(mesh.vertices);
  cloud.colors = std::move(mesh.vertex_colors);
  return cloud;
}

}  // namespace semap
