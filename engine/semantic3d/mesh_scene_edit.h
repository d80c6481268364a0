#pragma once
// Scene edits of a reconstructed street (no renderer): the labelled mesh's vehicles are moved,
// turned, deleted or duplicated in the mesh itself, and its frames' ground truth is then
// re-exported through semap export-gt. The edit list is io/scene_edits.h's (insert needs a
// model library and is refused here).
//
//  - Vehicles: the faces of a vehicle class (by name: vehicle, car, truck, bus) keep the
//    instance ids they have; those without one are split into connected components (shared
//    edges; CGAL's Polygon Mesh Processing), and each component of at least min_faces faces
//    and min_extent_m across gets the next free id. Smaller ones stay instance 0.
//  - A removed vehicle (moved or deleted) leaves the surface it covered open: the border edges
//    it shared with the rest are chained, and each chain is covered by a patch (a closed loop
//    with CGAL's triangulate_refine_and_fair_hole, an open chain by its polyline's
//    triangulation), labelled with the class most of the faces along the chain have (the
//    vehicle classes left out), or void (fill_vacated false).
//  - A moved or duplicated vehicle turns about the vertical through its centre (y is down),
//    then moves, then snaps to the ground: the ground faces (road, pavement, sidewalk,
//    misc-vegetation, terrain) under its new centre nearest to its bottom; with no ground
//    there it keeps its height, with a warning.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/label_set.h"
#include "core/mesh.h"
#include "core/pose.h"
#include "io/dataset.h"
#include "io/scene_edits.h"

namespace semap {

struct MeshSceneEditOptions {
  int min_faces = 20;         ///< a vehicle component has at least this many faces
  double min_extent_m = 2.5;  ///< and a bounding box diagonal at least this long
  bool fill_vacated = true;   ///< false: the vacated surface is covered by a void patch
  bool any_class = false;     ///< edit instances of any class, not only vehicles

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
};

struct MeshInstance {
  uint32_t id = 0;
  int label = 0;
  bool vehicle = false;  ///< of a vehicle class
  size_t faces = 0;
  Eigen::Vector3d lo, hi;  ///< bounding box in the mesh's world frame
};

/// Gives the vehicle faces without an instance their components' ids (above); returns every
/// instance of the mesh (vehicles and, with instances from elsewhere, the others), ascending.
/// Adds face_instances when the mesh has none.
std::vector<MeshInstance> LabelMeshVehicles(TriangleMesh& mesh, const LabelSet& labels,
                                            const MeshSceneEditOptions& options);

/// The instances of a labelled mesh (face_instances), ascending: class, faces, bounding box.
std::vector<MeshInstance> MeshInstancesOf(const TriangleMesh& mesh, const LabelSet& labels);

struct MeshSceneEditReport {
  std::vector<uint32_t> new_instances;  ///< per edit: a duplicate's id, else 0
  std::vector<uint32_t> removed;        ///< instances taken from where they stood
  int holes_faired = 0;                 ///< vacated loops refined and faired
  int holes_triangulated = 0;           ///< vacated chains covered by their polyline
  size_t patch_faces = 0;
  std::vector<std::string> warnings;
  nlohmann::json ToJson() const;
};

/// Applies `edits` to the labelled `mesh` (face labels and instances; LabelMeshVehicles first)
/// in order. Throws semap::Error naming the edit's index for an unknown instance, a
/// non-vehicle without any_class, or an insert.
MeshSceneEditReport ApplyMeshSceneEdits(TriangleMesh& mesh, const SceneEdits& edits,
                                        const LabelSet& labels,
                                        const MeshSceneEditOptions& options);

/// The pixels an edit vacated, over frames: those where the mesh before shows one of
/// `instances` and the mesh after does not; of them, how many show void (or nothing) after and
/// how many a labelled surface.
struct VacatedPixels {
  int64_t vacated = 0, void_after = 0, filled = 0;
  nlohmann::json ToJson() const;
};
VacatedPixels CountVacatedPixels(const Dataset& dataset, const std::vector<Pose>& world_from_ref,
                                 const TriangleMesh& before, const TriangleMesh& after,
                                 const std::vector<uint32_t>& instances, const LabelSet& labels,
                                 double max_depth_m);

}  // namespace semap
