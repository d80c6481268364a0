// Segmentation model file (docs/file-formats.md): little-endian
//   "SEMAPSEG" | uint32 version | uint64 n | n bytes of JSON header (with the fitted CRF's
//   parameters, ModelCrf, under "crf" when there are any) | body |
//   uint64 FNV-1a hash of every byte before it.
// A forest (version 2), body:
//   textons: float mean[17], inv_std[17], centres[k * 17] |
//   forest: uint32 roots, int32[roots], uint64 nodes, ForestNode[nodes], uint64 floats,
//           float[floats] leaf distributions
// A network (version 3), body: uint64 n, float[n] parameters (Network::Parameters' order).
#include <bit>
#include <cstring>
#include <ostream>

#include "core/checksum.h"
#include "core/error.h"
#include "core/label_set.h"
#include "io/atomic_file.h"
#include "io/json_fields.h"
#include "segmentation/segmentation_model.h"

namespace semap {
namespace {

static_assert(std::endian::native == std::endian::little, "model files are little-endian");
constexpr char kMagic[8] = {'S', 'E', 'M', 'A', 'P', 'S', 'E', 'G'};
constexpr char kFormat[] = "semap-segmentation-model";

class Writer {
 public:
  template <typename T>
  void Put(const T& v) {
    Bytes(&v, sizeof(T));
  }
  template <typename T>
  void PutArray(const std::vector<T>& v) {
    Bytes(v.data(), v.size() * sizeof(T));
  }
  void Bytes(const void* p, std::size_t n) { out_.append(static_cast<const char*>(p), n); }
  std::string& str() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(const std::string& bytes, std::size_t end, const std::filesystem::path& path)
      : bytes_(bytes), end_(end), path_(path) {}
  template <typename T>
  T Get(const char* what) {
    T v;
    Bytes(&v, sizeof(T), what);
    return v;
  }
  template <typename T>
  std::vector<T> GetArray(uint64_t count, const char* what) {
    if (count > (end_ - pos_) / sizeof(T)) Truncated(what);
    std::vector<T> v(count);
    Bytes(v.data(), count * sizeof(T), what);
    return v;
  }
  void Bytes(void* p, std::size_t n, const char* what) {
    if (n > end_ - pos_) Truncated(what);
    if (n == 0) return;  // an empty array's data() may be null, which memcpy must not see
    std::memcpy(p, bytes_.data() + pos_, n);
    pos_ += n;
  }
  std::size_t pos() const { return pos_; }

 private:
  [[noreturn]] void Truncated(const char* what) const {
    throw Error(path_, std::string("segmentation model is truncated (in the ") + what + ")");
  }
  const std::string& bytes_;
  std::size_t end_;
  std::size_t pos_ = 0;
  const std::filesystem::path& path_;
};

}  // namespace

void SegmentationModel::Save(const std::filesystem::path& path) const {
  nlohmann::json header = info_;
  const uint32_t version = network_ ? kNetworkFileVersion : kForestFileVersion;
  header["format"] = kFormat;
  header["version"] = version;
  header["label_set"] = label_set_;
  header["classes"] = class_names_;
  header["uses_depth"] = uses_depth_;
  if (crf_) header["crf"] = json::Write(*crf_);
  if (network_) {
    header["kind"] = kUnaryKindNames.Name(UnaryKind::kNetwork);
    header["network_width"] = network_->width();
    header["network_scale"] = network_->scale();
  } else {
    header["kind"] = kUnaryKindNames.Name(UnaryKind::kForest);
    header["cell_px"] = features_.cell_px;
    header["normalise"] = features_.normalise;
    header["orientation_bins"] = features_.orientation_bins;
    header["num_textons"] = textons_.size();
    header["num_trees"] = forest_.num_trees();
    header["num_nodes"] = forest_.nodes().size();
  }
  const std::string text = header.dump();

  Writer w;
  w.Bytes(kMagic, sizeof(kMagic));
  w.Put<uint32_t>(version);
  w.Put<uint64_t>(text.size());
  w.Bytes(text.data(), text.size());
  if (network_) {
    const std::vector<float> parameters = network_->Parameters();
    w.Put<uint64_t>(parameters.size());
    w.PutArray(parameters);
  } else {
    w.PutArray(textons_.mean());
    w.PutArray(textons_.inv_std());
    w.PutArray(textons_.centres());
    w.Put<uint32_t>(static_cast<uint32_t>(forest_.roots().size()));
    w.PutArray(forest_.roots());
    w.Put<uint64_t>(forest_.nodes().size());
    w.PutArray(forest_.nodes());
    w.Put<uint64_t>(forest_.leaves().size());
    w.PutArray(forest_.leaves());
  }
  w.Put<uint64_t>(Fnv1a(w.str()));
  WriteFileAtomically(path, [&](std::ostream& out) {
    out.write(w.str().data(), static_cast<std::streamsize>(w.str().size()));
  });
}

SegmentationModel SegmentationModel::Load(const std::filesystem::path& path) {
  const std::string bytes = ReadFileBytes(path);
  if (bytes.size() < sizeof(kMagic) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    throw Error(path, "not a Semap segmentation model (no SEMAPSEG signature)");
  }
  // The trailing hash is checked last so that a truncated file reports "truncated" first.
  const std::size_t body = bytes.size() >= sizeof(kMagic) + 8 ? bytes.size() - 8 : 0;
  Reader r(bytes, bytes.size(), path);
  char magic[8];
  r.Bytes(magic, sizeof(magic), "signature");
  const auto version = r.Get<uint32_t>("version");
  if (version != kForestFileVersion && version != kNetworkFileVersion) {
    throw Error(path, "segmentation model file version " + std::to_string(version) +
                          ", this Semap reads versions " + std::to_string(kForestFileVersion) +
                          " (forest) and " + std::to_string(kNetworkFileVersion) +
                          " (network); retrain with 'semap train'");
  }
  const bool network = version == kNetworkFileVersion;
  const auto header_size = r.Get<uint64_t>("header");
  std::string text(r.GetArray<char>(header_size, "header").data(), header_size);
  SegmentationModel m;
  nlohmann::json header;
  int num_textons = 0, network_width = 0;
  double network_scale = 0;
  try {
    header = nlohmann::json::parse(text);
    if (header.at("format").get<std::string>() != kFormat) {
      throw Error(path, "header format is not " + std::string(kFormat));
    }
    m.label_set_ = header.at("label_set").get<std::string>();
    m.class_names_ = header.at("classes").get<std::vector<std::string>>();
    m.uses_depth_ = header.at("uses_depth").get<bool>();
    if (network) {
      network_width = header.at("network_width").get<int>();
      network_scale = header.at("network_scale").get<double>();
    } else {
      m.features_.cell_px = header.at("cell_px").get<int>();
      m.features_.normalise = header.at("normalise").get<bool>();
      m.features_.orientation_bins = header.at("orientation_bins").get<int>();
      num_textons = header.at("num_textons").get<int>();
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(path, std::string("malformed segmentation model header: ") + e.what());
  }
  if (!LabelSet::Exists(m.label_set_)) {
    throw Error(path, "segmentation model names the label set '" + m.label_set_ +
                          "', which is not one of Semap's");
  }
  const bool sizes_ok =
      network ? network_width >= 4 && network_width <= 128 && network_scale > 0 &&
                    network_scale <= 1 && !m.uses_depth_
              : num_textons >= 1 && num_textons <= 256 && m.features_.cell_px >= 1 &&
                    m.features_.orientation_bins >= 0 && m.features_.orientation_bins <= 16;
  if (m.class_names_.empty() || m.class_names_.size() > 255 || !sizes_ok) {
    throw Error(path, "segmentation model header has out-of-range sizes");
  }
  m.info_ = nlohmann::json::object();
  for (const char* key : {"options", "training", "command"}) {
    if (header.contains(key)) m.info_[key] = header[key];
  }
  if (header.contains("crf")) {
    try {
      m.SetCrf(json::Read<ModelCrf>(header["crf"], "crf"));
    } catch (const Error& e) {
      throw Error(path, std::string("segmentation model header: ") + e.what());
    }
  }
  const auto nc = static_cast<int>(m.class_names_.size());
  const auto check_end = [&] {
    const auto stored_hash = r.Get<uint64_t>("checksum");
    if (r.pos() != bytes.size()) {
      throw Error(path, "segmentation model has " + std::to_string(bytes.size() - r.pos()) +
                            " unexpected trailing bytes");
    }
    if (stored_hash != Fnv1a(std::string_view(bytes).substr(0, body))) {
      throw Error(path, "segmentation model is corrupt (checksum mismatch)");
    }
  };
  if (network) {
    const auto parameters = r.GetArray<float>(r.Get<uint64_t>("network"), "network");
    check_end();
    m.network_.emplace(network_width, nc, network_scale, parameters, path.string());
    return m;
  }

  auto mean = r.GetArray<float>(kNumFilters, "textons");
  auto inv_std = r.GetArray<float>(kNumFilters, "textons");
  auto centres = r.GetArray<float>(static_cast<uint64_t>(num_textons) * kNumFilters, "textons");
  m.textons_ = TextonDictionary(std::move(mean), std::move(inv_std), std::move(centres));
  const auto num_roots = r.Get<uint32_t>("forest");
  auto roots = r.GetArray<int32_t>(num_roots, "forest roots");
  auto nodes = r.GetArray<ForestNode>(r.Get<uint64_t>("forest"), "forest nodes");
  auto leaves = r.GetArray<float>(r.Get<uint64_t>("forest"), "forest leaves");
  if (num_roots == 0 || leaves.size() % nc != 0) {
    throw Error(path, "segmentation model forest has inconsistent sizes");
  }
  check_end();
  m.forest_ = Forest(nc, std::move(roots), std::move(nodes), std::move(leaves));
  m.forest_.Validate(kNumPointChannelsNoDepth + (m.uses_depth_ ? kNumDepthCues : 0),
                     NumContextChannels(num_textons, m.features_, m.uses_depth_), path.string());
  return m;
}

}  // namespace semap
