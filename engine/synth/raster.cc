#include "synth/raster.h"

#include <algorithm>
#include <cmath>

namespace semap::synth {
namespace {

constexpr double kGuardPx = 256;  ///< clipping margin around the image

int64_t FloorDiv(int64_t a, int64_t b) {  // b > 0
  const int64_t q = a / b;
  return (a % b != 0 && a < 0) ? q - 1 : q;
}
int64_t CeilDiv(int64_t a, int64_t b) { return -FloorDiv(-a, b); }  // b > 0

/// Sutherland-Hodgman clipping of a convex polygon by plane f(p) = w . p >= 0.
int ClipPolygon(const Vec3* in, int n, const Vec3& w, double offset, Vec3* out) {
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3& a = in[i];
    const Vec3& b = in[(i + 1) % n];
    const double fa = w.dot(a) - offset, fb = w.dot(b) - offset;
    if (fa >= 0) out[m++] = a;
    if ((fa >= 0) != (fb >= 0)) out[m++] = a + (fa / (fa - fb)) * (b - a);
  }
  return m;
}

}  // namespace

void ClipAndProject(const std::array<Vec3, 3>& triangle_in_cam, const CameraPlane& plane,
                    const PinholeCamera& camera, double near_m, int32_t primitive,
                    int32_t sample_radius, std::vector<ScreenTriangle>* out) {
  // Planes as (w, offset) with inside w . p >= offset; the side planes keep projected
  // coordinates within the guard band so that fixed-point products stay exact.
  const double u_lo = -kGuardPx, u_hi = camera.width - 1 + kGuardPx;
  const double v_lo = -kGuardPx, v_hi = camera.height - 1 + kGuardPx;
  const std::array<std::pair<Vec3, double>, 5> planes = {{
      {Vec3(0, 0, 1), near_m},
      {Vec3(camera.fx, 0, camera.cx - u_lo), 0.0},
      {Vec3(-camera.fx, 0, u_hi - camera.cx), 0.0},
      {Vec3(0, camera.fy, camera.cy - v_lo), 0.0},
      {Vec3(0, -camera.fy, v_hi - camera.cy), 0.0},
  }};
  std::array<Vec3, 12> buffer_a, buffer_b;
  Vec3* poly = buffer_a.data();
  Vec3* next = buffer_b.data();
  int n = 3;
  for (int k = 0; k < 3; ++k) poly[k] = triangle_in_cam[k];
  for (const auto& [w, offset] : planes) {
    bool all_inside = true;
    for (int k = 0; k < n && all_inside; ++k) all_inside = w.dot(poly[k]) - offset >= 0;
    if (all_inside) continue;
    n = ClipPolygon(poly, n, w, offset, next);
    std::swap(poly, next);
    if (n < 3) return;
  }

  ScreenTriangle tri;
  tri.primitive = primitive;
  // 1/z is affine in the image: 1/z = (n . ray(u, v)) / d with ray = ((u-cx)/fx, (v-cy)/fy, 1).
  tri.inv_z_u = static_cast<float>(plane.normal.x() / (camera.fx * plane.d));
  tri.inv_z_v = static_cast<float>(plane.normal.y() / (camera.fy * plane.d));
  tri.inv_z_0 = static_cast<float>((plane.normal.z() - plane.normal.x() * camera.cx / camera.fx -
                                    plane.normal.y() * camera.cy / camera.fy) /
                                   plane.d);
  std::array<int64_t, 12> px, py;
  for (int k = 0; k < n; ++k) {
    const double u = camera.fx * poly[k].x() / poly[k].z() + camera.cx;
    const double v = camera.fy * poly[k].y() / poly[k].z() + camera.cy;
    px[k] = std::llround(u * kSubpixel);
    py[k] = std::llround(v * kSubpixel);
  }
  for (int k = 1; k + 1 < n; ++k) {
    tri.x = {px[0], px[k], px[k + 1]};
    tri.y = {py[0], py[k], py[k + 1]};
    const int64_t area = (tri.x[1] - tri.x[0]) * (tri.y[2] - tri.y[0]) -
                         (tri.y[1] - tri.y[0]) * (tri.x[2] - tri.x[0]);
    if (area == 0) continue;
    if (area < 0) {
      std::swap(tri.x[1], tri.x[2]);
      std::swap(tri.y[1], tri.y[2]);
    }
    const int64_t x0 = std::min({tri.x[0], tri.x[1], tri.x[2]}) - sample_radius;
    const int64_t x1 = std::max({tri.x[0], tri.x[1], tri.x[2]}) + sample_radius;
    const int64_t y0 = std::min({tri.y[0], tri.y[1], tri.y[2]}) - sample_radius;
    const int64_t y1 = std::max({tri.y[0], tri.y[1], tri.y[2]}) + sample_radius;
    tri.x_min = static_cast<int>(std::max<int64_t>(0, CeilDiv(x0, kSubpixel)));
    tri.x_max = static_cast<int>(std::min<int64_t>(camera.width - 1, FloorDiv(x1, kSubpixel)));
    tri.y_min = static_cast<int>(std::max<int64_t>(0, CeilDiv(y0, kSubpixel)));
    tri.y_max = static_cast<int>(std::min<int64_t>(camera.height - 1, FloorDiv(y1, kSubpixel)));
    if (tri.x_min > tri.x_max || tri.y_min > tri.y_max) continue;
    out->push_back(tri);
  }
}

void RasterizeRows(const std::vector<ScreenTriangle>& triangles, const std::vector<int>& ids,
                   const std::vector<SampleOffset>& samples, int row_begin, int row_end, int width,
                   float* inv_z, int32_t* primitive) {
  const size_t stride = samples.size();
  for (const int id : ids) {
    const ScreenTriangle& t = triangles[id];
    // Edge k from vertex k to k+1: E(p) = a p.x + b p.y + c, >= 0 inside. Shared edges are
    // owned by exactly one of their two triangles (top-left rule as a sign convention).
    std::array<int64_t, 3> a, b, c, bias;
    for (int k = 0; k < 3; ++k) {
      const int j = (k + 1) % 3;
      a[k] = -(t.y[j] - t.y[k]);
      b[k] = t.x[j] - t.x[k];
      c[k] = -(a[k] * t.x[k] + b[k] * t.y[k]);
      const bool inclusive = a[k] > 0 || (a[k] == 0 && b[k] > 0);
      bias[k] = inclusive ? 0 : 1;
    }
    const int y0 = std::max(t.y_min, row_begin), y1 = std::min(t.y_max, row_end - 1);
    for (int y = y0; y <= y1; ++y) {
      for (size_t s = 0; s < stride; ++s) {
        // Sample s of pixel x is at (x kSubpixel + ox, y kSubpixel + oy).
        const int64_t ox = samples[s].x, oy = samples[s].y;
        int64_t lo = t.x_min, hi = t.x_max;
        for (int k = 0; k < 3 && lo <= hi; ++k) {
          const int64_t row = a[k] * ox + b[k] * (y * kSubpixel + oy) + c[k];
          const int64_t step = a[k] * kSubpixel;  // E at sample of pixel x = step x + row >= bias
          if (step > 0) {
            lo = std::max(lo, CeilDiv(bias[k] - row, step));
          } else if (step < 0) {
            hi = std::min(hi, FloorDiv(row - bias[k], -step));
          } else if (row < bias[k]) {
            hi = lo - 1;
          }
        }
        if (lo > hi) continue;
        const size_t row_index = static_cast<size_t>(y) * width;
        float* zrow = inv_z + row_index * stride + s;
        int32_t* prow = primitive + row_index * stride + s;
        const float sx = static_cast<float>(ox) / kSubpixel;
        const float sy = static_cast<float>(oy) / kSubpixel;
        const float base = t.inv_z_v * (static_cast<float>(y) + sy) + t.inv_z_0;
        for (int64_t x = lo; x <= hi; ++x) {
          const float z = t.inv_z_u * (static_cast<float>(x) + sx) + base;
          if (z > zrow[x * stride]) {
            zrow[x * stride] = z;
            prow[x * stride] = t.primitive;
          }
        }
      }
    }
  }
}

}  // namespace semap::synth
