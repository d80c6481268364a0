#pragma once
// A CPU z-buffer of a triangle mesh seen from one camera: for every pixel the nearest face, its
// depth and the face corner (vertex) nearest to the surface point. It decides visibility for
// face labelling (a pixel votes only for the face it sees, so occluded faces get no votes) and
// renders labelled meshes back into cameras.

#include <opencv2/core/mat.hpp>

#include "core/camera.h"
#include "core/mesh.h"
#include "core/pose.h"

namespace semap {

struct FaceBufferOptions {
  /// Near clipping plane, metres along the optical axis; triangles crossing it are clipped.
  double near_m = 0.1;
  /// Surface points deeper than this (metres along the optical axis) are not drawn: they
  /// neither see nor hide anything, since nearer geometry wins the depth test anyway.
  double max_depth_m = 30;
  /// Also fill FaceBuffer::corner (costs a perspective-correct barycentric per pixel).
  bool corners = false;

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
};

struct FaceBuffer {
  cv::Mat depth;   ///< CV_32FC1, metres along the optical axis; +inf where no face is drawn
  cv::Mat face;    ///< CV_32SC1, face index; -1 where no face is drawn
  cv::Mat corner;  ///< CV_8UC1 (when asked for): 0..2, the face vertex of largest barycentric
};

/// Renders `mesh` into `camera` placed by `cam_from_world`. Both faces of a triangle are drawn
/// (fused meshes have no reliable orientation). Pixel centres sit at integer coordinates.
FaceBuffer RenderFaceBuffer(const TriangleMesh& mesh, const PinholeCamera& camera,
                            const Pose& cam_from_world, const FaceBufferOptions& options);

}  // namespace semap
