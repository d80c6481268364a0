#include "semantic3d/face_buffer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "core/error.h"

namespace semap {
namespace {

// A polygon corner after near-plane clipping: camera-frame position and its barycentric
// coordinates in the original triangle (so that clipped pieces still report the right corner).
struct ClipVertex {
  Eigen::Vector3f p;
  Eigen::Vector3f bary;
};

// Sutherland-Hodgman against z >= near: a triangle becomes at most a quadrilateral.
int ClipNear(const std::array<ClipVertex, 3>& in, float near, std::array<ClipVertex, 4>& out) {
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    const ClipVertex& a = in[i];
    const ClipVertex& b = in[(i + 1) % 3];
    const bool a_in = a.p.z() >= near, b_in = b.p.z() >= near;
    if (a_in) out[n++] = a;
    if (a_in != b_in) {
      const float t = (near - a.p.z()) / (b.p.z() - a.p.z());
      out[n++] = {a.p + t * (b.p - a.p), a.bary + t * (b.bary - a.bary)};
    }
  }
  return n;
}

class Rasteriser {
 public:
  Rasteriser(const PinholeCamera& camera, const FaceBufferOptions& options, FaceBuffer& buffer)
      : camera_(camera),
        max_depth_(static_cast<float>(options.max_depth_m)),
        corners_(options.corners),
        buffer_(buffer) {}

  // Draws one triangle given in camera coordinates (all z >= near).
  void Draw(const ClipVertex& a, const ClipVertex& b, const ClipVertex& c, int face) {
    const std::array<const ClipVertex*, 3> v = {&a, &b, &c};
    std::array<float, 3> u{}, w{}, inv_z{};
    for (int i = 0; i < 3; ++i) {
      inv_z[i] = 1.0F / v[i]->p.z();
      u[i] = static_cast<float>(camera_.fx * v[i]->p.x() * inv_z[i] + camera_.cx);
      w[i] = static_cast<float>(camera_.fy * v[i]->p.y() * inv_z[i] + camera_.cy);
    }
    const float area = (u[1] - u[0]) * (w[2] - w[0]) - (u[2] - u[0]) * (w[1] - w[0]);
    if (!(std::abs(area) > 1e-12F)) return;
    const int x0 = std::max(0, static_cast<int>(std::ceil(std::min({u[0], u[1], u[2]}))));
    const int x1 =
        std::min(camera_.width - 1, static_cast<int>(std::floor(std::max({u[0], u[1], u[2]}))));
    const int y0 = std::max(0, static_cast<int>(std::ceil(std::min({w[0], w[1], w[2]}))));
    const int y1 =
        std::min(camera_.height - 1, static_cast<int>(std::floor(std::max({w[0], w[1], w[2]}))));
    const float inv_area = 1.0F / area;
    for (int y = y0; y <= y1; ++y) {
      float* depth_row = buffer_.depth.ptr<float>(y);
      int* face_row = buffer_.face.ptr<int>(y);
      for (int x = x0; x <= x1; ++x) {
        // Screen-space barycentrics from the edge functions, normalised by the signed area so
        // that both windings are drawn.
        const float l0 = ((u[1] - x) * (w[2] - y) - (u[2] - x) * (w[1] - y)) * inv_area;
        const float l1 = ((u[2] - x) * (w[0] - y) - (u[0] - x) * (w[2] - y)) * inv_area;
        const float l2 = 1.0F - l0 - l1;
        if (l0 < 0 || l1 < 0 || l2 < 0) continue;
        // 1/z is affine in screen space.
        const float z = 1.0F / (l0 * inv_z[0] + l1 * inv_z[1] + l2 * inv_z[2]);
        if (z > max_depth_ || z >= depth_row[x]) continue;
        depth_row[x] = z;
        face_row[x] = face;
        if (corners_) {
          const Eigen::Vector3f bary =
              z * (l0 * inv_z[0] * a.bary + l1 * inv_z[1] * b.bary + l2 * inv_z[2] * c.bary);
          int best = 0;
          bary.maxCoeff(&best);
          buffer_.corner.at<uint8_t>(y, x) = static_cast<uint8_t>(best);
        }
      }
    }
  }

 private:
  const PinholeCamera& camera_;
  float max_depth_;
  bool corners_;
  FaceBuffer& buffer_;
};

}  // namespace

void FaceBufferOptions::Check() const {
  if (!(near_m > 0)) throw Error("face buffer options: near plane must be > 0 m");
  if (!(max_depth_m > near_m)) {
    throw Error("face buffer options: maximum depth must exceed the near plane");
  }
}

FaceBuffer RenderFaceBuffer(const TriangleMesh& mesh, const PinholeCamera& camera,
                            const Pose& cam_from_world, const FaceBufferOptions& options) {
  options.Check();
  SEMAP_CHECK(camera.width > 0 && camera.height > 0) << "camera without image size";
  FaceBuffer buffer;
  buffer.depth = cv::Mat(camera.height, camera.width, CV_32FC1,
                         cv::Scalar(std::numeric_limits<float>::infinity()));
  buffer.face = cv::Mat(camera.height, camera.width, CV_32SC1, cv::Scalar(-1));
  if (options.corners) buffer.corner = cv::Mat::zeros(camera.height, camera.width, CV_8UC1);

  const Eigen::Matrix3f rotation = cam_from_world.linear().cast<float>();
  const Eigen::Vector3f translation = cam_from_world.translation().cast<float>();
  std::vector<Eigen::Vector3f> in_cam(mesh.vertices.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    in_cam[i] = rotation * mesh.vertices[i] + translation;
  }
  // Frustum test per vertex: bit 0..3 outside left/right/top/bottom, bit 4 beyond max depth,
  // bit 5 before the near plane. A face is skipped when all its vertices share an outside bit.
  const float near = static_cast<float>(options.near_m);
  const float far = static_cast<float>(options.max_depth_m);
  const float left = static_cast<float>(-0.5 - camera.cx) / static_cast<float>(camera.fx);
  const float right =
      static_cast<float>(camera.width - 0.5 - camera.cx) / static_cast<float>(camera.fx);
  const float top = static_cast<float>(-0.5 - camera.cy) / static_cast<float>(camera.fy);
  const float bottom =
      static_cast<float>(camera.height - 0.5 - camera.cy) / static_cast<float>(camera.fy);
  std::vector<uint8_t> outside(in_cam.size());
  for (size_t i = 0; i < in_cam.size(); ++i) {
    const Eigen::Vector3f& p = in_cam[i];
    outside[i] = static_cast<uint8_t>((p.x() < left * p.z()) | (p.x() > right * p.z()) << 1 |
                                      (p.y() < top * p.z()) << 2 | (p.y() > bottom * p.z()) << 3 |
                                      (p.z() > far) << 4 | (p.z() < near) << 5);
  }

  Rasteriser rasteriser(camera, options, buffer);
  static const Eigen::Vector3f kCorner[3] = {Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(),
                                             Eigen::Vector3f::UnitZ()};
  std::array<ClipVertex, 4> clipped;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& face = mesh.faces[f];
    if ((outside[face[0]] & outside[face[1]] & outside[face[2]]) != 0) continue;
    const std::array<ClipVertex, 3> tri = {ClipVertex{in_cam[face[0]], kCorner[0]},
                                           ClipVertex{in_cam[face[1]], kCorner[1]},
                                           ClipVertex{in_cam[face[2]], kCorner[2]}};
    const int id = static_cast<int>(f);
    if (((outside[face[0]] | outside[face[1]] | outside[face[2]]) & 32) == 0) {
      rasteriser.Draw(tri[0], tri[1], tri[2], id);
      continue;
    }
    const int n = ClipNear(tri, near, clipped);
    for (int k = 1; k + 1 < n; ++k) rasteriser.Draw(clipped[0], clipped[k], clipped[k + 1], id);
  }
  return buffer;
}

}  // namespace semap
