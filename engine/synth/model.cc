#include "synth/model.h"

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "synth/random.h"

namespace semap::synth {

ModelBuilder::ModelBuilder(Model* model) : model_(model) { SEMAP_CHECK(model != nullptr); }

uint32_t ModelBuilder::AddSurface(const Surface& surface) {
  model_->surfaces.push_back(surface);
  return static_cast<uint32_t>(model_->surfaces.size() - 1);
}

uint32_t ModelBuilder::AddPlanarSurface(Surface surface, const Vec3& origin_in_local,
                                        const Vec3& u_in_local, const Vec3& v_in_local) {
  surface.mapping = Mapping::kPlanar;
  surface.origin = (model_from_local_ * origin_in_local).cast<float>();
  surface.u_axis = (model_from_local_.linear() * u_in_local.normalized()).cast<float>();
  surface.v_axis = (model_from_local_.linear() * v_in_local.normalized()).cast<float>();
  return AddSurface(surface);
}

int ModelBuilder::AddVertex(const Vec3& point_in_local) {
  model_->mesh.vertices.push_back((model_from_local_ * point_in_local).cast<float>());
  return static_cast<int>(model_->mesh.vertices.size() - 1);
}

void ModelBuilder::AddFace(int a, int b, int c, uint32_t surface, const Vec3& outward_in_local) {
  SEMAP_CHECK(surface < model_->surfaces.size());
  const auto& v = model_->mesh.vertices;
  const Eigen::Vector3f normal = (v[b] - v[a]).cross(v[c] - v[a]);
  const Eigen::Vector3f outward = (model_from_local_.linear() * outward_in_local).cast<float>();
  if (normal.dot(outward) < 0) std::swap(b, c);
  model_->mesh.faces.emplace_back(a, b, c);
  model_->mesh.face_labels.push_back(label_);
  model_->mesh.face_instances.push_back(instance_);
  model_->face_surfaces.push_back(surface);
}

void ModelBuilder::AddQuad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d,
                           uint32_t surface, const Vec3& outward_in_local) {
  const int ia = AddVertex(a), ib = AddVertex(b), ic = AddVertex(c), id = AddVertex(d);
  AddFace(ia, ib, ic, surface, outward_in_local);
  AddFace(ia, ic, id, surface, outward_in_local);
}

void ModelBuilder::AddBox(const Vec3& lo, const Vec3& hi, const std::array<uint32_t, 6>& surfaces) {
  const auto corner = [&](int x, int y, int z) {
    return Vec3(x ? hi.x() : lo.x(), y ? hi.y() : lo.y(), z ? hi.z() : lo.z());
  };
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      // The four corners of the face with coordinate `axis` fixed at `side`, in cyclic order.
      std::array<Vec3, 4> q;
      for (int k = 0; k < 4; ++k) {
        const int p = (k == 1 || k == 2) ? 1 : 0, r = (k >= 2) ? 1 : 0;
        int c[3];
        c[axis] = side;
        c[(axis + 1) % 3] = p;
        c[(axis + 2) % 3] = r;
        q[k] = corner(c[0], c[1], c[2]);
      }
      Vec3 outward = Vec3::Zero();
      outward[axis] = side ? 1 : -1;
      AddQuad(q[0], q[1], q[2], q[3], surfaces[2 * axis + side], outward);
    }
  }
}

void ModelBuilder::AddBox(const Vec3& lo, const Vec3& hi, uint32_t surface) {
  AddBox(lo, hi, {surface, surface, surface, surface, surface, surface});
}

void ModelBuilder::AddCylinder(const Vec3& base, double radius, double y0, double y1, int segments,
                               uint32_t side_surface, uint32_t cap0_surface,
                               uint32_t cap1_surface) {
  SEMAP_CHECK(segments >= 3);
  std::vector<int> bottom, top;
  for (int k = 0; k < segments; ++k) {
    const double a = 2 * std::numbers::pi * k / segments;
    const double x = base.x() + radius * std::cos(a), z = base.z() + radius * std::sin(a);
    bottom.push_back(AddVertex({x, y0, z}));
    top.push_back(AddVertex({x, y1, z}));
  }
  const Vec3 axis_down(0, y1 > y0 ? 1 : -1, 0);  // from y0 towards y1
  const int c0 = AddVertex({base.x(), y0, base.z()}), c1 = AddVertex({base.x(), y1, base.z()});
  for (int k = 0; k < segments; ++k) {
    const int n = (k + 1) % segments;
    const double a = 2 * std::numbers::pi * (k + 0.5) / segments;
    const Vec3 out(std::cos(a), 0, std::sin(a));
    AddFace(bottom[k], bottom[n], top[n], side_surface, out);
    AddFace(bottom[k], top[n], top[k], side_surface, out);
    AddFace(c0, bottom[k], bottom[n], cap0_surface, -axis_down);
    AddFace(c1, top[k], top[n], cap1_surface, axis_down);
  }
}

void ModelBuilder::AddEllipsoid(const Vec3& centre, const Vec3& radii, int rings, int segments,
                                uint32_t surface, double lumpiness, uint32_t seed) {
  SEMAP_CHECK(rings >= 2 && segments >= 3);
  // Vertex grid over latitude (ring 0 = one pole, ring `rings` = the other) and longitude.
  std::vector<int> ids;
  std::vector<Vec3> directions;
  for (int r = 0; r <= rings; ++r) {
    const double theta = std::numbers::pi * r / rings;
    for (int k = 0; k < segments; ++k) {
      const double phi = 2 * std::numbers::pi * k / segments;
      const Vec3 dir(std::sin(theta) * std::cos(phi), std::cos(theta),
                     std::sin(theta) * std::sin(phi));
      const bool pole = r == 0 || r == rings;
      const uint32_t key = pole ? static_cast<uint32_t>(r) : static_cast<uint32_t>(r * 977 + k);
      const double bump = 1 + lumpiness * (2 * UnitFrom32(Hash32(seed ^ (key * 0x9e3779b9u))) - 1);
      ids.push_back(AddVertex(centre + bump * dir.cwiseProduct(radii)));
      directions.push_back(dir);
      if (pole) break;  // one vertex per pole
    }
  }
  const auto at = [&](int r, int k) {
    if (r == 0) return 0;
    if (r == rings) return static_cast<int>(ids.size()) - 1;
    return 1 + (r - 1) * segments + (k % segments);
  };
  for (int r = 0; r < rings; ++r) {
    for (int k = 0; k < segments; ++k) {
      const int a = at(r, k), b = at(r, k + 1), c = at(r + 1, k + 1), d = at(r + 1, k);
      const Vec3 out = (directions[a] + directions[b] + directions[c] + directions[d]).normalized();
      if (r != 0) AddFace(ids[a], ids[b], ids[c], surface, out);
      if (r != rings - 1) AddFace(ids[a], ids[c], ids[d], surface, out);
    }
  }
}

}  // namespace semap::synth
