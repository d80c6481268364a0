#pragma once
// Geometry with appearance: a TriangleMesh whose faces carry a class, an instance and a
// Surface (material + texture frame) for the renderer, and a builder for simple solids.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "core/mesh.h"
#include "core/pose.h"

namespace semap::synth {

/// What a surface looks like; the renderer's shading (synth/shading.h) implements each one.
enum class Material : uint8_t {
  kAsphalt,
  kLaneMarking,
  kKerb,
  kPaving,
  kGrass,
  kFacadePlaster,  ///< painted facade with a window grid (planar mapping: u along, v up)
  kFacadeBrick,    ///< brick facade with a window grid (planar mapping: u along, v up)
  kRoof,
  kCarPaint,
  kCarWindow,  ///< cabin side: glass inset in paint (planar over width x height; variant 1:
               ///< with a centre pillar)
  kTyre,
  kLight,
  kMetal,
  kBark,
  kFoliage,
  kHedge,
  kSkin,
  kCloth,
  kSignFace,  ///< a round traffic sign (planar mapping over a width x height plate)
  kShopSign,  ///< lettering on a coloured board (planar mapping over width x height)
  kBrickWall,
  kFence,
};

/// How surface coordinates (u, v) in metres are derived from a point in the model frame.
enum class Mapping : uint8_t {
  kPlanar,  ///< u = (p - origin) . u_axis, v = (p - origin) . v_axis
  kBox,     ///< the two model axes most orthogonal to the face normal (seamless on boxes)
};

struct Surface {
  Material material = Material::kAsphalt;
  Mapping mapping = Mapping::kBox;
  Eigen::Vector3f origin{0, 0, 0};          ///< model frame, metres (planar mapping)
  Eigen::Vector3f u_axis{1, 0, 0};          ///< unit, model frame (planar mapping)
  Eigen::Vector3f v_axis{0, 0, 1};          ///< unit, model frame (planar mapping)
  Eigen::Vector3f color{0.5f, 0.5f, 0.5f};  ///< base albedo, RGB in [0, 1]
  float width = 0, height = 0;              ///< extent in metres along u and v (facades, signs)
  float cell_u = 0, cell_v = 0;  ///< pattern period in metres (facades: window columns, floors)
  uint8_t variant = 0;           ///< material-specific (facades: 1 = shop front ground floor)
  uint32_t seed = 0;             ///< varies the pattern between instances
};

/// A mesh with face_labels and face_instances filled, one surface index per face, in its own
/// frame (the world for the static world, the vehicle frame for moving vehicles).
struct Model {
  TriangleMesh mesh;
  std::vector<uint32_t> face_surfaces;
  std::vector<Surface> surfaces;

  size_t num_faces() const { return mesh.num_faces(); }
};

/// Appends solids to a Model. Geometry is given in a local frame placed by the current
/// transform (model_from_local); every face is oriented counter-clockwise seen from outside.
class ModelBuilder {
 public:
  explicit ModelBuilder(Model* model);

  uint32_t AddSurface(const Surface& surface);
  /// `surface` with planar mapping whose origin and axes are given in the local frame (converted
  /// to the model frame through the current transform).
  uint32_t AddPlanarSurface(Surface surface, const Vec3& origin_in_local, const Vec3& u_in_local,
                            const Vec3& v_in_local);
  /// Class id and instance id of the faces added from now on.
  void SetPart(uint8_t label, uint32_t instance) {
    label_ = label;
    instance_ = instance;
  }
  void SetTransform(const Pose& model_from_local) { model_from_local_ = model_from_local; }
  const Pose& transform() const { return model_from_local_; }

  /// A vertex (local frame) for AddFace.
  int AddVertex(const Vec3& point_in_local);
  /// A face over vertices from AddVertex, flipped if needed so that its normal has a positive
  /// component along `outward_in_local`.
  void AddFace(int a, int b, int c, uint32_t surface, const Vec3& outward_in_local);
  /// A planar convex quad a-b-c-d (in order around it), oriented along `outward_in_local`.
  void AddQuad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, uint32_t surface,
               const Vec3& outward_in_local);
  /// An axis-aligned box [lo, hi] of the local frame; surfaces of faces -x, +x, -y, +y, -z, +z.
  void AddBox(const Vec3& lo, const Vec3& hi, const std::array<uint32_t, 6>& surfaces);
  void AddBox(const Vec3& lo, const Vec3& hi, uint32_t surface);
  /// A closed cylinder around the local y axis through `base` (x, z), from y0 to y1; the caps
  /// at y0 and y1 get their own surfaces.
  void AddCylinder(const Vec3& base, double radius, double y0, double y1, int segments,
                   uint32_t side_surface, uint32_t cap0_surface, uint32_t cap1_surface);
  void AddCylinder(const Vec3& base, double radius, double y0, double y1, int segments,
                   uint32_t surface) {
    AddCylinder(base, radius, y0, y1, segments, surface, surface, surface);
  }
  /// A closed ellipsoid; each vertex's radius is scaled by 1 + lumpiness * noise (seeded), for
  /// tree canopies.
  void AddEllipsoid(const Vec3& centre, const Vec3& radii, int rings, int segments,
                    uint32_t surface, double lumpiness, uint32_t seed);

 private:
  Model* model_;
  Pose model_from_local_ = Pose::Identity();
  uint8_t label_ = 0;
  uint32_t instance_ = 0;
};

}  // namespace semap::synth
