#include "synth/scene_edit.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>
#include <set>

#include "core/error.h"
#include "core/label_set.h"
#include "synth/objects.h"
#include "synth/random.h"

namespace semap::synth {
namespace {

// The vehicle library: shapes for AddCar.
CarShape ModelShape(const std::string& name) {
  CarShape shape;
  if (name == "sedan") {
    shape.length_m = 4.6, shape.width_m = 1.8, shape.height_m = 1.45;
  } else if (name == "hatchback") {
    shape.length_m = 3.9, shape.width_m = 1.75, shape.height_m = 1.5;
  } else if (name == "suv") {
    shape.length_m = 4.7, shape.width_m = 1.9, shape.height_m = 1.75;
  } else if (name == "van") {
    shape.length_m = 5.2, shape.width_m = 2.0, shape.height_m = 2.1;
  }
  return shape;
}

struct Bounds {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector3d hi = -lo;
  void Add(const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  /// The centre of the footprint on the ground (y down: the bottom is the largest y).
  Eigen::Vector3d BottomCentre() const {
    return {(lo.x() + hi.x()) / 2, hi.y(), (lo.z() + hi.z()) / 2};
  }
};

Bounds BoundsOf(const PlacedObject& object) {
  Bounds b;
  for (const Eigen::Vector3f& v : object.model.mesh.vertices) {
    b.Add(object.world_from_object * v.cast<double>());
  }
  return b;
}

// The highest ground face (instance 0 of the static model: road, markings, kerbs, pavements,
// verges) under a horizontal point.
class Ground {
 public:
  explicit Ground(const Model& model) : mesh_(model.mesh) {
    for (size_t f = 0; f < mesh_.num_faces(); ++f) {
      if (mesh_.face_instances[f] == 0) faces_.push_back(static_cast<uint32_t>(f));
    }
  }
  /// The ground's y under (x, z), NaN when there is none.
  double YAt(double x, double z) const {
    double best = std::numeric_limits<double>::quiet_NaN();
    for (const uint32_t f : faces_) {
      const auto& face = mesh_.faces[f];
      const Eigen::Vector3d a = mesh_.vertices[face[0]].cast<double>();
      const Eigen::Vector3d b = mesh_.vertices[face[1]].cast<double>();
      const Eigen::Vector3d c = mesh_.vertices[face[2]].cast<double>();
      const double det = (b.x() - a.x()) * (c.z() - a.z()) - (c.x() - a.x()) * (b.z() - a.z());
      if (std::abs(det) < 1e-12) continue;  // vertical (a kerb face)
      const double l1 = ((x - a.x()) * (c.z() - a.z()) - (c.x() - a.x()) * (z - a.z())) / det;
      const double l2 = ((b.x() - a.x()) * (z - a.z()) - (x - a.x()) * (b.z() - a.z())) / det;
      if (l1 < 0 || l2 < 0 || l1 + l2 > 1) continue;
      const double y = a.y() + l1 * (b.y() - a.y()) + l2 * (c.y() - a.y());
      if (std::isnan(best) || y < best) best = y;  // y is down: the highest face
    }
    return best;
  }

 private:
  const TriangleMesh& mesh_;
  std::vector<uint32_t> faces_;
};

class Editor {
 public:
  Editor(World& world, const SceneEditOptions& options)
      : world_(world),
        options_(options),
        ids_(ClassIds::FromLabelSet(LabelSet::Load("road13"))),
        ground_(world.static_model) {
    for (const PlacedObject& o : world.objects) placed_.insert(o.instance);
    for (const MovingVehicle& v : world.moving_vehicles) moving_.insert(v.instance);
    deleted_.insert(world.deleted.begin(), world.deleted.end());
  }

  uint32_t Apply(const SceneEdit& edit, size_t index) {
    where_ = "edit " + std::to_string(index);
    if (edit.op == SceneEdit::Op::kInsert) return Insert(edit, index);
    const uint32_t id = edit.instance;
    if (id == 0 || id > world_.instances.size() || deleted_.count(id)) {
      Fail("unknown instance " + std::to_string(id) +
           (deleted_.count(id) ? " (deleted by an earlier edit)" : ""));
    }
    const InstanceInfo& info = world_.instances[id - 1];
    if (info.label != ids_.vehicle && !options_.any_class) {
      Fail("instance " + std::to_string(id) + " is a " + info.kind +
           ", not a vehicle (--any-class edits it)");
    }
    if (moving_.count(id)) {
      if (edit.op != SceneEdit::Op::kDelete) {
        Fail("instance " + std::to_string(id) + " is a moving vehicle: it can only be deleted");
      }
      std::erase_if(world_.moving_vehicles,
                    [id](const MovingVehicle& v) { return v.instance == id; });
      Deleted(id);
      return 0;
    }
    if (!placed_.count(id)) {
      SplitOffInstances(world_, {id});
      placed_.insert(id);
    }
    if (edit.op == SceneEdit::Op::kDelete) {
      std::erase_if(world_.objects, [id](const PlacedObject& o) { return o.instance == id; });
      Deleted(id);
      return 0;
    }
    if (edit.op == SceneEdit::Op::kMove) {
      PlacedObject& object = Object(id);
      Place(object, edit.translate, edit.rotate_deg, info.label == ids_.vehicle);
      touched_.insert(id);
      return 0;
    }
    PlacedObject copy = Object(id);  // duplicate
    copy.instance = NewInstance(info.label, info.kind);
    std::fill(copy.model.mesh.face_instances.begin(), copy.model.mesh.face_instances.end(),
              copy.instance);
    Place(copy, edit.translate, edit.rotate_deg, info.label == ids_.vehicle);
    return Add(std::move(copy));
  }

  /// The overlaps of the objects edited with the others.
  std::vector<std::string> Overlaps() const {
    std::vector<std::string> found;
    struct Vertices {
      std::vector<cv::Point2f> xz;
      std::vector<double> y;
    };
    std::map<uint32_t, Vertices> others;  // every instance's vertices but the ground's
    for (const PlacedObject& o : world_.objects) {
      Vertices& points = others[o.instance];
      for (const Eigen::Vector3f& v : o.model.mesh.vertices) {
        const Eigen::Vector3d p = o.world_from_object * v.cast<double>();
        points.xz.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.z()));
        points.y.push_back(p.y());
      }
    }
    const TriangleMesh& mesh = world_.static_model.mesh;
    std::vector<char> done(mesh.num_vertices(), 0);
    for (size_t f = 0; f < mesh.num_faces(); ++f) {
      const uint32_t id = mesh.face_instances[f];
      if (id == 0) continue;
      for (int c = 0; c < 3; ++c) {
        const int v = mesh.faces[f][c];
        if (done[v]) continue;
        done[v] = 1;
        others[id].xz.emplace_back(mesh.vertices[v].x(), mesh.vertices[v].z());
        others[id].y.push_back(mesh.vertices[v].y());
      }
    }
    for (const uint32_t id : touched_) {
      const auto self = others.find(id);
      if (self == others.end()) continue;  // deleted after it was edited
      const auto [top, bottom] = std::minmax_element(self->second.y.begin(), self->second.y.end());
      std::vector<cv::Point2f> hull;
      cv::convexHull(self->second.xz, hull);
      for (const auto& [other, points] : others) {
        if (other == id || (touched_.count(other) && other < id)) continue;  // each pair once
        // The other's vertices at heights this one spans, so that a lamp's arm above a car or
        // a tree's canopy over it is no overlap.
        std::vector<cv::Point2f> level;
        for (size_t k = 0; k < points.xz.size(); ++k) {
          if (points.y[k] >= *top && points.y[k] <= *bottom) level.push_back(points.xz[k]);
        }
        if (level.size() < 3) continue;
        std::vector<cv::Point2f> other_hull, common;
        cv::convexHull(level, other_hull);
        if (cv::intersectConvexConvex(hull, other_hull, common) > 0.01f) {
          found.push_back("instance " + std::to_string(id) + " overlaps instance " +
                          std::to_string(other) + " (" + world_.instances[other - 1].kind + ")");
        }
      }
    }
    return found;
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const { throw Error(where_ + ": " + what); }

  PlacedObject& Object(uint32_t id) {
    const auto it = std::find_if(world_.objects.begin(), world_.objects.end(),
                                 [id](const PlacedObject& o) { return o.instance == id; });
    SEMAP_CHECK(it != world_.objects.end()) << id;
    return *it;
  }

  void Deleted(uint32_t id) {
    deleted_.insert(id);
    world_.deleted.push_back(id);
    touched_.erase(id);
  }

  uint32_t NewInstance(uint8_t label, const std::string& kind) {
    const auto id = static_cast<uint32_t>(world_.instances.size() + 1);
    if (id > 65535) Fail("more than 65535 instances do not fit 16-bit instance images");
    world_.instances.push_back({id, label, kind});
    return id;
  }

  uint32_t Add(PlacedObject object) {
    const uint32_t id = object.instance;
    placed_.insert(id);
    touched_.insert(id);
    world_.objects.push_back(std::move(object));  // the largest id: the order holds
    return id;
  }

  // Turns `object` about the vertical through its centre, moves it, and puts a vehicle on the
  // ground under its centre.
  void Place(PlacedObject& object, const Eigen::Vector3d& translate, double rotate_deg,
             bool vehicle) const {
    const Eigen::Vector3d centre = BoundsOf(object).BottomCentre();
    Pose turn = Pose::Identity();
    turn.linear() = SceneEditYaw(rotate_deg);
    turn.translation() = centre + translate - turn.linear() * centre;
    object.world_from_object = turn * object.world_from_object;
    if (vehicle) Snap(object);
  }

  void Snap(PlacedObject& object) const {
    const Eigen::Vector3d bottom = BoundsOf(object).BottomCentre();
    const double ground = ground_.YAt(bottom.x(), bottom.z());
    if (std::isnan(ground)) {
      Fail("no ground under (" + std::to_string(bottom.x()) + ", " + std::to_string(bottom.z()) +
           "): the world ends there");
    }
    object.world_from_object.translation().y() += ground - bottom.y();
  }

  uint32_t Insert(const SceneEdit& edit, size_t index) {
    const std::vector<std::string>& names = VehicleModelNames();
    if (std::find(names.begin(), names.end(), edit.model) == names.end()) {
      std::string known;
      for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
      Fail("unknown model \"" + edit.model + "\" (known: " + known + ")");
    }
    for (int k = 0; k < 3; ++k) {
      if (!(edit.color[k] >= 0 && edit.color[k] <= 255)) Fail("colour values must be in 0..255");
    }
    CarShape shape = ModelShape(edit.model);
    shape.paint = (edit.color / 255.0).cast<float>();
    shape.seed = static_cast<uint32_t>(HashCombine(0x5CE4E, index));
    PlacedObject object;
    object.instance = NewInstance(ids_.vehicle, "inserted_" + edit.model);
    ModelBuilder builder(&object.model);
    AddCar(shape, ids_, object.instance, &builder);
    object.world_from_object.linear() = SceneEditYaw(edit.yaw_deg);
    object.world_from_object.translation() = edit.position;
    Snap(object);
    return Add(std::move(object));
  }

  World& world_;
  SceneEditOptions options_;
  ClassIds ids_;
  Ground ground_;
  std::set<uint32_t> placed_, moving_, deleted_, touched_;
  std::string where_;
};

}  // namespace

const std::vector<std::string>& VehicleModelNames() {
  static const std::vector<std::string> names = {"sedan", "hatchback", "suv", "van"};
  return names;
}

std::vector<InstanceBox> InstanceBoxes(const World& world) {
  std::map<uint32_t, Bounds> bounds;
  for (const PlacedObject& o : world.objects) bounds[o.instance] = BoundsOf(o);
  const TriangleMesh& mesh = world.static_model.mesh;
  for (size_t f = 0; f < mesh.num_faces(); ++f) {
    if (const uint32_t id = mesh.face_instances[f]; id > 0) {
      for (int c = 0; c < 3; ++c) bounds[id].Add(mesh.vertices[mesh.faces[f][c]].cast<double>());
    }
  }
  std::vector<InstanceBox> boxes;
  boxes.reserve(bounds.size());
  for (const auto& [id, b] : bounds) boxes.push_back({id, b.lo, b.hi});
  return boxes;
}

SceneEditReport ApplySceneEdits(World& world, const semap::SceneEdits& edits,
                                const SceneEditOptions& options) {
  Editor editor(world, options);
  SceneEditReport report;
  for (size_t i = 0; i < edits.edits.size(); ++i) {
    report.new_instances.push_back(editor.Apply(edits.edits[i], i));
  }
  report.warnings = editor.Overlaps();
  if (options.strict && !report.warnings.empty()) {
    throw Error("scene edits: " + report.warnings.front() + " (without --strict a warning)");
  }
  return report;
}

}  // namespace semap::synth
