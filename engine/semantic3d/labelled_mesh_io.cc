#include "semantic3d/labelled_mesh_io.h"

#include <bit>
#include <ostream>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/ply.h"

namespace semap {
namespace {

template <typename T>
void Put(std::ostream& out, const T& value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

Rgb ColorOf(const LabelSet& labels, uint8_t id) {
  if (labels.IsClass(id) || (labels.has_void() && id == labels.void_id())) {
    return labels.at(id).color;
  }
  return {0, 0, 0};
}

void CheckCount(const std::filesystem::path& path, size_t expected, size_t actual,
                const char* what) {
  if (actual != expected) {
    throw Error(path, std::string("cannot write labelled mesh: ") + std::to_string(actual) + " " +
                          what + " for " + std::to_string(expected) + " elements");
  }
}

}  // namespace

void WriteLabelledMesh(const std::filesystem::path& path, const TriangleMesh& mesh,
                       const std::vector<uint8_t>& face_labels,
                       const std::vector<uint8_t>& vertex_labels,
                       const std::vector<float>& face_confidence, const LabelSet& labels,
                       const std::vector<uint32_t>& face_instances) {
  static_assert(std::endian::native == std::endian::little, "PLY writer assumes little endian");
  CheckCount(path, mesh.faces.size(), face_labels.size(), "face labels");
  CheckCount(path, mesh.vertices.size(), vertex_labels.size(), "vertex labels");
  CheckCount(path, mesh.faces.size(), face_confidence.size(), "face confidences");
  const bool instances = !face_instances.empty();
  if (instances) CheckCount(path, mesh.faces.size(), face_instances.size(), "face instances");
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\ncomment written by Semap (label set "
        << labels.name() << ")\nelement vertex " << mesh.vertices.size()
        << "\nproperty float x\nproperty float y\nproperty float z\n"
           "property uchar red\nproperty uchar green\nproperty uchar blue\n"
           "property uchar label\nelement face "
        << mesh.faces.size()
        << "\nproperty list uchar int vertex_indices\nproperty uchar label\n"
           "property uchar red\nproperty uchar green\nproperty uchar blue\n"
           "property float quality\n"
        << (instances ? "property uint instance\n" : "") << "end_header\n";
    for (size_t v = 0; v < mesh.vertices.size(); ++v) {
      out.write(reinterpret_cast<const char*>(mesh.vertices[v].data()), 3 * sizeof(float));
      const Rgb rgb = ColorOf(labels, vertex_labels[v]);
      out.write(reinterpret_cast<const char*>(rgb.data()), 3);
      Put<uint8_t>(out, vertex_labels[v]);
    }
    for (size_t f = 0; f < mesh.faces.size(); ++f) {
      Put<uint8_t>(out, 3);
      out.write(reinterpret_cast<const char*>(mesh.faces[f].data()), 3 * sizeof(int));
      Put<uint8_t>(out, face_labels[f]);
      const Rgb rgb = ColorOf(labels, face_labels[f]);
      out.write(reinterpret_cast<const char*>(rgb.data()), 3);
      Put<float>(out, face_confidence[f]);
      if (instances) Put<uint32_t>(out, face_instances[f]);
    }
  });
}

void WriteLabelledMesh(const std::filesystem::path& path, const TriangleMesh& mesh,
                       const LabelSet& labels) {
  std::vector<uint8_t> vertex_labels(mesh.num_vertices(), labels.void_id());
  for (size_t f = 0; f < mesh.num_faces() && f < mesh.face_labels.size(); ++f) {
    for (int c = 0; c < 3; ++c) vertex_labels[mesh.faces[f][c]] = mesh.face_labels[f];
  }
  const std::vector<float> quality =
      mesh.face_quality.empty() ? std::vector<float>(mesh.num_faces(), 1.0f) : mesh.face_quality;
  WriteLabelledMesh(path, mesh, mesh.face_labels, vertex_labels, quality, labels,
                    mesh.face_instances);
}

LabelledMesh ReadLabelledMesh(const std::filesystem::path& path, const LabelSet& labels) {
  LabelledMesh out;
  out.mesh = ReadPlyMesh(path);
  if (out.mesh.face_labels.size() != out.mesh.faces.size() || out.mesh.faces.empty()) {
    throw Error(path, "is not a labelled mesh (no faces with a \"label\" property)");
  }
  for (size_t f = 0; f < out.mesh.face_labels.size(); ++f) {
    const uint8_t id = out.mesh.face_labels[f];
    if (!labels.IsClass(id) && !(labels.has_void() && id == labels.void_id())) {
      throw Error(path, "face " + std::to_string(f) + " has label " + std::to_string(id) +
                            ", not a class of label set " + labels.name());
    }
  }
  // Vertex labels are a vertex property, which ReadPlyMesh leaves out; the point-cloud reader
  // keeps them.
  out.vertex_labels = ReadPlyPointCloud(path).labels;
  const uint8_t void_id = labels.has_void() ? labels.void_id() : 255;
  if (out.vertex_labels.size() != out.mesh.vertices.size()) {
    out.vertex_labels.assign(out.mesh.vertices.size(), void_id);
  }
  return out;
}

}  // namespace semap
