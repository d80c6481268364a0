#include "groundmap/ground_map.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "core/error.h"
#include "crf/energy.h"
#include "io/atomic_file.h"

namespace semap {
namespace {

constexpr char kTileMagic[8] = {'S', 'E', 'M', 'A', 'P', 'G', 'M', 'V'};
constexpr std::uint32_t kTileVersion = 1;
// Tiles kept in memory while solving: a tile and its 8 neighbours plus room for the next row.
constexpr std::size_t kSolveCacheTiles = 12;

std::int64_t Pack(const TileKey& key) {
  return (static_cast<std::int64_t>(key.x) << 32) | static_cast<std::uint32_t>(key.z);
}

TileKey Unpack(std::int64_t packed) {
  return {static_cast<int>(packed >> 32), static_cast<int>(static_cast<std::uint32_t>(packed))};
}

std::int64_t FloorDiv(std::int64_t a, std::int64_t b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}

}  // namespace

void GroundMapOptions::Check() const {
  if (!(cell_m > 0 && std::isfinite(cell_m))) throw Error("groundmap: cell size must be > 0");
  if (!(patch_near_m >= 0 && patch_far_m > patch_near_m)) {
    throw Error("groundmap: the patch needs 0 <= near < far");
  }
  if (!(patch_half_width_m > 0)) throw Error("groundmap: the patch half width must be > 0");
  if (!(weight_distance_m > 0)) throw Error("groundmap: the weight distance must be > 0");
  if (!(ground_band_m > 0 && std::isfinite(ground_band_m))) {
    throw Error("groundmap: the ground band must be > 0");
  }
  if (!(footprint_weight >= 0 && std::isfinite(footprint_weight))) {
    throw Error("groundmap: the footprint weight must be >= 0");
  }
  if (!(footprint_max_height_m > ground_band_m && std::isfinite(footprint_max_height_m))) {
    throw Error("groundmap: the footprint's maximum height must exceed the ground band");
  }
  if (!(footprint_offset_m >= 0 && std::isfinite(footprint_offset_m))) {
    throw Error("groundmap: the footprint offset must be >= 0");
  }
  if (!(overhang_m >= 0 && std::isfinite(overhang_m))) {
    throw Error("groundmap: the overhang distance must be >= 0");
  }
  if (!(depth_far_m > 0 && std::isfinite(depth_far_m))) {
    throw Error("groundmap: the depth vote's range must be > 0");
  }
  if (tile_cells < 16 || tile_cells > 8192) throw Error("groundmap: tile cells must be 16..8192");
  if (!(keep_radius_m > 0)) throw Error("groundmap: the keep radius must be > 0");
  if (!(gamma >= 0 && std::isfinite(gamma))) throw Error("groundmap: gamma must be >= 0");
  if (connectivity != 4 && connectivity != 8) throw Error("groundmap: connectivity is 4 or 8");
  if (crf_margin_cells < 0 || crf_margin_cells >= tile_cells) {
    throw Error("groundmap: the CRF margin must be in [0, tile cells)");
  }
  expansion.Check();
}

CellInTile FindCell(std::int64_t cx, std::int64_t cz, int tile_cells) {
  const TileKey key{static_cast<int>(FloorDiv(cx, tile_cells)),
                    static_cast<int>(FloorDiv(cz, tile_cells))};
  return {key, static_cast<std::size_t>((cx - std::int64_t{key.x} * tile_cells) +
                                        (cz - std::int64_t{key.z} * tile_cells) * tile_cells)};
}

std::uint8_t GroundMapSolution::Label(std::int64_t cx, std::int64_t cz, bool after_crf) const {
  const CellInTile cell = FindCell(cx, cz, tile_cells);
  const auto it = tiles.find(cell.key);
  if (it == tiles.end()) return kUnobserved;
  return after_crf ? it->second.crf[cell.index] : it->second.unary[cell.index];
}

GroundMap::GroundMap(const LabelSet& labels, GroundMapOptions options,
                     std::filesystem::path tile_dir)
    : options_(std::move(options)), tile_dir_(std::move(tile_dir)), map_index_of_(256, -1) {
  options_.Check();
  const std::optional<uint8_t> sky = labels.IdOf("sky");
  for (int id = 0; id < labels.num_classes(); ++id) {
    if (sky && id == *sky) continue;
    map_index_of_[id] = static_cast<int>(map_classes_.size());
    map_classes_.push_back(id);
  }
  if (map_classes_.size() < 2) throw Error("groundmap: the label set needs two non-sky classes");
  flat_.assign(256, 0);
  for (const std::string& name : options_.flat_classes) {
    const std::optional<uint8_t> id = labels.IdOf(name);
    if (!id) throw Error("groundmap: flat class '" + name + "' is not in " + labels.name());
    flat_[*id] = 1;
  }
}

std::filesystem::path GroundMap::TilePath(const TileKey& key) const {
  return tile_dir_ / ("votes_" + std::to_string(key.x) + "_" + std::to_string(key.z) + ".gmv");
}

void GroundMap::WriteTile(const TileKey& key, const VoteTile& tile) const {
  const int s = stride();
  std::uint64_t count = 0;
  const std::size_t cells = tile.data.size() / s;
  for (std::size_t c = 0; c < cells; ++c) count += tile.data[c * s + s - 1] > 0;
  WriteFileAtomically(TilePath(key), [&](std::ostream& out) {
    const std::int32_t header[4] = {options_.tile_cells, s - 1, key.x, key.z};
    out.write(kTileMagic, 8);
    out.write(reinterpret_cast<const char*>(&kTileVersion), 4);
    out.write(reinterpret_cast<const char*>(&options_.cell_m), 8);
    out.write(reinterpret_cast<const char*>(header), sizeof(header));
    out.write(reinterpret_cast<const char*>(&count), 8);
    // Sparse: only observed cells, so tiles crossed by a narrow street stay small.
    for (std::size_t c = 0; c < cells; ++c) {
      if (tile.data[c * s + s - 1] <= 0) continue;
      const auto index = static_cast<std::uint32_t>(c);
      out.write(reinterpret_cast<const char*>(&index), 4);
      out.write(reinterpret_cast<const char*>(&tile.data[c * s]), 4 * s);
    }
  });
}

GroundMap::VoteTile GroundMap::ReadTile(const std::filesystem::path& path,
                                        const TileKey& key) const {
  const std::string bytes = ReadFileBytes(path);
  const int s = stride();
  constexpr std::size_t kHeader = 8 + 4 + 8 + 16 + 8;
  if (bytes.size() < kHeader || std::memcmp(bytes.data(), kTileMagic, 8) != 0) {
    throw Error(path, "not a ground-map vote tile");
  }
  std::uint32_t version = 0;
  double cell_m = 0;
  std::int32_t header[4];
  std::uint64_t count = 0;
  std::memcpy(&version, bytes.data() + 8, 4);
  std::memcpy(&cell_m, bytes.data() + 12, 8);
  std::memcpy(header, bytes.data() + 20, 16);
  std::memcpy(&count, bytes.data() + 36, 8);
  if (version != kTileVersion) throw Error(path, "vote tile version " + std::to_string(version));
  if (cell_m != options_.cell_m || header[0] != options_.tile_cells || header[1] != s - 1 ||
      header[2] != key.x || header[3] != key.z) {
    throw Error(path, "written with another cell size, tile size, label count or position");
  }
  const std::size_t record = 4 + 4 * static_cast<std::size_t>(s);
  const std::size_t cells = static_cast<std::size_t>(options_.tile_cells) * options_.tile_cells;
  if (count > cells || bytes.size() != kHeader + count * record) {
    throw Error(path, "size does not match its cell count (truncated?)");
  }
  VoteTile tile;
  tile.data.assign(cells * s, 0.0F);
  for (std::uint64_t r = 0; r < count; ++r) {
    const char* p = bytes.data() + kHeader + r * record;
    std::uint32_t index = 0;
    std::memcpy(&index, p, 4);
    if (index >= cells) throw Error(path, "cell index out of range");
    std::memcpy(&tile.data[index * s], p + 4, 4 * s);
  }
  return tile;
}

GroundMap::VoteTile* GroundMap::Fetch(const TileKey& key, bool create) {
  const std::int64_t packed = Pack(key);
  auto it = resident_.find(packed);
  if (it == resident_.end()) {
    if (on_disk_.count(key)) {
      it = resident_.emplace(packed, ReadTile(TilePath(key), key)).first;
      ++tiles_read_;
    } else if (create) {
      VoteTile tile;
      tile.data.assign(
          static_cast<std::size_t>(options_.tile_cells) * options_.tile_cells * stride(), 0.0F);
      it = resident_.emplace(packed, std::move(tile)).first;
      known_.insert(key);
    } else {
      return nullptr;
    }
    NoteResidency();
  }
  it->second.last_use = ++clock_;
  return &it->second;
}

void GroundMap::Evict(const TileKey& key) {
  const auto it = resident_.find(Pack(key));
  if (it == resident_.end()) return;
  if (it->second.dirty || !on_disk_.count(key)) {
    EnsureWritableDir(tile_dir_);
    WriteTile(key, it->second);
    on_disk_.insert(key);
    ++tiles_written_;
  }
  resident_.erase(it);
}

void GroundMap::NoteResidency() {
  peak_resident_ = std::max(peak_resident_, static_cast<int>(resident_.size()));
}

FrameVotes GroundMap::AddFrame(const cv::Mat& labels, const PinholeCamera& camera,
                               const Pose& world_from_cam, const GroundPlane& plane,
                               const cv::Mat& depth) {
  if (labels.type() != CV_8UC1 || labels.cols != camera.width || labels.rows != camera.height) {
    throw Error("groundmap: label image of " + std::to_string(labels.cols) + "x" +
                std::to_string(labels.rows) + " (type " + std::to_string(labels.type()) +
                ") for a camera of " + std::to_string(camera.width) + "x" +
                std::to_string(camera.height) + " (CV_8UC1 expected)");
  }
  const bool by_depth = options_.vote == GroundMapOptions::Vote::kDepth;
  if (by_depth && (depth.type() != CV_32FC1 || depth.size() != labels.size())) {
    throw Error("groundmap: the depth vote needs a CV_32FC1 depth map of the labels' size, got " +
                std::to_string(depth.cols) + "x" + std::to_string(depth.rows) + " (type " +
                std::to_string(depth.type()) + ")");
  }
  if (!world_from_cam.matrix().allFinite()) throw Error("groundmap: non-finite camera pose");
  // Validates the plane against the pose (unit normal, positive height, not vertical).
  const GroundHomography homography(camera, world_from_cam, plane);

  const Mat3 r = world_from_cam.linear();
  const Vec3 c = world_from_cam.translation();
  const double inv_cell = 1.0 / options_.cell_m;
  const std::int64_t tile = options_.tile_cells;
  const int s = stride();
  const bool uniform = options_.weighting == GroundMapOptions::Weighting::kUniform;
  const double inv_d0_sq = 1.0 / (options_.weight_distance_m * options_.weight_distance_m);
  const GroundMapOptions& o = options_;
  FrameVotes votes;
  TileKey last_key{0, 0};
  VoteTile* last_tile = nullptr;
  // One vote of map label m at the cell under camera point `p` (its footprint on the plane's
  // x-z grid: the cells are columns of the world's vertical), seen at `ground` (the point on
  // the plane below it, for the patch and the distance weight).
  const auto vote = [&](int m, const Vec3& p, const Vec3& ground, float weight) {
    if (ground.z() < o.patch_near_m || ground.z() > o.patch_far_m ||
        std::abs(ground.x()) > o.patch_half_width_m || (by_depth && ground.z() > o.depth_far_m)) {
      return false;
    }
    const Vec3 w = r * p + c;
    const auto cx = static_cast<std::int64_t>(std::floor(w.x() * inv_cell));
    const auto cz = static_cast<std::int64_t>(std::floor(w.z() * inv_cell));
    const CellInTile at = FindCell(cx, cz, tile);
    if (last_tile == nullptr || !(at.key == last_key)) {
      last_tile = Fetch(at.key, true);
      last_tile->dirty = true;
      last_key = at.key;
    }
    if (!uniform) weight *= static_cast<float>(1.0 / (1.0 + ground.squaredNorm() * inv_d0_sq));
    float* cell = &last_tile->data[at.index * s];
    cell[m] += weight;
    cell[s - 1] += weight;
    ++votes.pixels;
    votes.weight += weight;
    return true;
  };
  const Vec3& n = plane.normal;
  const auto footprint_weight = static_cast<float>(o.footprint_weight);
  // Per image column, the last object point (above the band) met above the current row. A ground
  // point below it in the image but farther away, within overhang_m of its footprint, lies under
  // the object (the road seen between a car's wheels): it says nothing about the surface seen
  // from above there, so it does not vote.
  struct Overhead {
    double depth = 0;  // 0: none yet
    Vec3 foot;
  };
  std::vector<Overhead> overhead(by_depth && o.overhang_m > 0 ? labels.cols : 0);
  const auto under_object = [&](int u, const Vec3& ground, double z) {
    if (overhead.empty()) return false;
    const Overhead& a = overhead[u];
    return a.depth > 0 && z > a.depth && (ground - a.foot).norm() <= o.overhang_m;
  };
  for (int v = 0; v < labels.rows; ++v) {
    const uint8_t* row = labels.ptr<uint8_t>(v);
    const float* d_row = by_depth ? depth.ptr<float>(v) : nullptr;
    const double ry = (v - camera.cy) / camera.fy;
    const double partial = n.y() * ry + n.z();
    for (int u = 0; u < labels.cols; ++u) {
      const int m = map_index_of_[row[u]];
      if (m < 0) continue;  // sky, void
      const double rx = (u - camera.cx) / camera.fx;
      const double denom = n.x() * rx + partial;  // > 0: the ray meets the plane ahead
      if (by_depth) {
        const double d = d_row[u];
        if (d > 0 && std::isfinite(d)) {
          const Vec3 p(rx * d, ry * d, d);
          const double h = plane.height - n.dot(p);  // above the plane (n points down)
          if (h < -o.ground_band_m || h > o.footprint_max_height_m) continue;
          const Vec3 foot = p + h * n;
          const bool ground = h <= o.ground_band_m;
          if (ground && under_object(u, foot, d)) continue;
          if (!ground && !overhead.empty()) overhead[u] = {d, foot};
          if (!ground && footprint_weight <= 0) continue;
          // Only the ground's own surface votes where it is seen; an object's seen surface (a
          // car's tyres in the band too) is its footprint's near edge and votes behind it, away
          // from the camera's foot, horizontally.
          Vec3 at = p;
          if (!ground || !flat_[row[u]]) {
            const Vec3 away = foot - plane.height * n;
            const double away_m = away.norm();
            if (away_m > 1e-9) at += (o.footprint_offset_m / away_m) * away;
          }
          if (vote(m, at, foot, ground ? 1.0F : footprint_weight) && !ground) {
            ++votes.footprints;
          }
          continue;
        }
        if (!flat_[row[u]]) continue;  // no depth: only a flat class may use the plane
      }
      if (denom <= 1e-9) continue;            // at or above the horizon
      const double t = plane.height / denom;  // camera z of the ground point
      const Vec3 p(rx * t, ry * t, t);
      if (by_depth && under_object(u, p, t)) continue;
      if (vote(m, p, p, 1.0F) && by_depth) ++votes.flat;
    }
  }
  // Tiles whose nearest point is beyond the keep radius leave memory.
  const double tile_m = tile * options_.cell_m;
  std::vector<TileKey> far;
  for (const auto& [packed, t] : resident_) {
    const TileKey key{static_cast<int>(packed >> 32), static_cast<int>(packed & 0xffffffff)};
    const double dx = std::max({key.x * tile_m - c.x(), 0.0, c.x() - (key.x + 1) * tile_m});
    const double dz = std::max({key.z * tile_m - c.z(), 0.0, c.z() - (key.z + 1) * tile_m});
    if (std::hypot(dx, dz) > options_.keep_radius_m) far.push_back(key);
  }
  for (const TileKey& key : far) Evict(key);
  return votes;
}

std::vector<float> GroundMap::CellVotes(std::int64_t cx, std::int64_t cz) {
  const CellInTile at = FindCell(cx, cz, options_.tile_cells);
  const VoteTile* t = Fetch(at.key, false);
  if (t == nullptr) return std::vector<float>(stride(), 0.0F);
  const float* cell = &t->data[at.index * stride()];
  return {cell, cell + stride()};
}

TileLabels GroundMap::SolveTile(const TileKey& key, double& energy_before, double& energy_after,
                                std::int64_t& observed) {
  const int tile = options_.tile_cells;
  const int margin = options_.crf_margin_cells;
  const int side = tile + 2 * margin;
  const int s = stride();
  const int labels = s - 1;
  // Votes of the tile and its margin, gathered from up to 8 neighbours.
  std::vector<float> region(static_cast<std::size_t>(side) * side * s, 0.0F);
  const std::int64_t x0 = std::int64_t{key.x} * tile - margin;
  const std::int64_t z0 = std::int64_t{key.z} * tile - margin;
  const int reach = margin > 0 ? 1 : 0;
  for (int dz = -reach; dz <= reach; ++dz) {
    for (int dx = -reach; dx <= reach; ++dx) {
      const TileKey n{key.x + dx, key.z + dz};
      const VoteTile* t = Fetch(n, false);
      if (t == nullptr) continue;
      const std::int64_t nx0 = std::int64_t{n.x} * tile;
      const std::int64_t nz0 = std::int64_t{n.z} * tile;
      const std::int64_t ax = std::max(x0, nx0), bx = std::min(x0 + side, nx0 + tile);
      const std::int64_t az = std::max(z0, nz0), bz = std::min(z0 + side, nz0 + tile);
      for (std::int64_t z = az; z < bz; ++z) {
        std::memcpy(&region[((ax - x0) + (z - z0) * side) * s],
                    &t->data[((ax - nx0) + (z - nz0) * tile) * s], 4 * s * (bx - ax));
      }
    }
  }
  std::vector<int> node_of(static_cast<std::size_t>(side) * side, -1);
  int nodes = 0;
  for (std::size_t i = 0; i < node_of.size(); ++i) {
    if (region[i * s + labels] > 0) node_of[i] = nodes++;
  }
  TileLabels out;
  const std::size_t cells = static_cast<std::size_t>(tile) * tile;
  out.crf.assign(cells, GroundMapSolution::kUnobserved);
  out.unary.assign(cells, GroundMapSolution::kUnobserved);
  out.confidence.assign(cells, 0);
  if (nodes == 0) return out;

  crf::Energy energy(nodes, labels);
  for (std::size_t i = 0; i < node_of.size(); ++i) {
    if (node_of[i] < 0) continue;
    const float* v = &region[i * s];
    const std::span<float> u = energy.unary(node_of[i]);
    const double denom = labels + v[labels];
    for (int l = 0; l < labels; ++l) u[l] = static_cast<float>(-std::log((1.0 + v[l]) / denom));
  }
  const auto gamma = static_cast<float>(options_.gamma);
  const auto diagonal = static_cast<float>(options_.gamma / std::sqrt(2.0));
  for (int z = 0; z < side; ++z) {
    for (int x = 0; x < side; ++x) {
      const int a = node_of[x + z * side];
      if (a < 0) continue;
      auto link = [&](int nx, int nz, float w) {
        if (nx < 0 || nx >= side || nz >= side) return;
        const int b = node_of[nx + nz * side];
        if (b >= 0) energy.AddPottsEdge(a, b, w);
      };
      link(x + 1, z, gamma);
      link(x, z + 1, gamma);
      if (options_.connectivity == 8) {
        link(x + 1, z + 1, diagonal);
        link(x - 1, z + 1, diagonal);
      }
    }
  }
  std::vector<crf::Label> unary_labels = energy.UnaryArgmin();
  std::vector<crf::Label> crf_labels = unary_labels;
  if (options_.run_crf && options_.gamma > 0) {
    const crf::ExpansionSummary summary =
        crf::AlphaExpansion(energy, crf_labels, options_.expansion);
    energy_before += summary.initial_energy;
    energy_after += summary.final_energy;
  } else {
    const double e = energy.Evaluate(unary_labels);
    energy_before += e;
    energy_after += e;
  }
  for (int z = 0; z < tile; ++z) {
    for (int x = 0; x < tile; ++x) {
      const std::size_t r = (x + margin) + static_cast<std::size_t>(z + margin) * side;
      const int node = node_of[r];
      if (node < 0) continue;
      const std::size_t c = x + static_cast<std::size_t>(z) * tile;
      const float* v = &region[r * s];
      out.crf[c] = static_cast<std::uint8_t>(map_classes_[crf_labels[node]]);
      out.unary[c] = static_cast<std::uint8_t>(map_classes_[unary_labels[node]]);
      out.confidence[c] = static_cast<std::uint8_t>(
          std::lround(255.0 * (1.0 + v[crf_labels[node]]) / (labels + v[labels])));
      ++observed;
    }
  }
  return out;
}

GroundMapSolution GroundMap::Solve(Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  GroundMapSolution solution;
  solution.cell_m = options_.cell_m;
  solution.tile_cells = options_.tile_cells;
  progress.BeginStage("groundmap crf", static_cast<std::int64_t>(known_.size()));
  for (const TileKey& key : known_) {
    solution.tiles[key] =
        SolveTile(key, solution.energy_before, solution.energy_after, solution.observed_cells);
    // Least recently used tiles leave memory so that solving stays bounded too.
    while (resident_.size() > kSolveCacheTiles) {
      const auto oldest = std::min_element(
          resident_.begin(), resident_.end(),
          [](const auto& a, const auto& b) { return a.second.last_use < b.second.last_use; });
      Evict({static_cast<int>(oldest->first >> 32), static_cast<int>(oldest->first & 0xffffffff)});
    }
    progress.Advance();
  }
  progress.EndStage();
  solution.crf_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return solution;
}

void GroundMap::WriteTiles() {
  for (auto& [packed, tile] : resident_) {
    const TileKey key = Unpack(packed);
    if (!tile.dirty && on_disk_.count(key)) continue;
    EnsureWritableDir(tile_dir_);
    WriteTile(key, tile);
    tile.dirty = false;
    on_disk_.insert(key);
    ++tiles_written_;
  }
}

void GroundMap::AddVotes(const std::filesystem::path& tile_dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(tile_dir, ec)) {
    throw Error(tile_dir, "is not a folder of ground-map vote tiles");
  }
  std::vector<std::pair<TileKey, std::filesystem::path>> files;
  for (const auto& entry : std::filesystem::directory_iterator(tile_dir)) {
    const std::string name = entry.path().filename().string();
    TileKey key;
    char tail = 0;
    if (!name.ends_with(".gmv") ||
        std::sscanf(name.c_str(), "votes_%d_%d.gm%c", &key.x, &key.z, &tail) != 3) {
      continue;  // not a vote tile (e.g. an interrupted write's temporary file)
    }
    files.emplace_back(key, entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& [key, path] : files) {
    const VoteTile votes = ReadTile(path, key);
    VoteTile* tile = Fetch(key, true);
    for (std::size_t i = 0; i < votes.data.size(); ++i) tile->data[i] += votes.data[i];
    tile->dirty = true;
    Evict(key);  // one tile in memory at a time, however large the map
  }
}

GroundMapStats GroundMap::stats() const {
  GroundMapStats s;
  s.tiles = static_cast<int>(known_.size());
  s.resident_tiles = static_cast<int>(resident_.size());
  s.peak_resident_tiles = peak_resident_;
  s.tiles_written = tiles_written_;
  s.tiles_read = tiles_read_;
  const double tile_mb =
      4.0 * options_.tile_cells * options_.tile_cells * stride() / (1024.0 * 1024.0);
  s.resident_mb = tile_mb * s.resident_tiles;
  s.peak_resident_mb = tile_mb * peak_resident_;
  return s;
}

}  // namespace semap
