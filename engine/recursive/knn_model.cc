#include "recursive/knn_model.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <nanoflann.hpp>

#include "core/checksum.h"
#include "core/error.h"
#include "core/label_set.h"
#include "io/atomic_file.h"

namespace semap {
namespace {

constexpr char kMagic[8] = {'S', 'E', 'M', 'A', 'P', 'R', 'K', 'N'};
// Version 2 ends with the FNV-1a checksum of every byte before it.
constexpr std::uint32_t kVersion = 2;
constexpr float kEpsilon = 0.5F;
constexpr int kMaxK = 64;

template <typename T>
void Put(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

class Reader {
 public:
  Reader(std::filesystem::path path, std::string_view bytes)
      : path_(std::move(path)), bytes_(bytes) {}
  template <typename T>
  T Get(const char* what) {
    T value;
    Read(&value, sizeof(T), what);
    return value;
  }
  void Read(void* out, std::size_t size, const char* what) {
    if (bytes_.size() - pos_ < size) Fail(std::string("truncated in the ") + what);
    if (size == 0) return;  // an empty array's data() may be null, which memcpy must not see
    std::memcpy(out, bytes_.data() + pos_, size);
    pos_ += size;
  }
  [[noreturn]] void Fail(const std::string& problem) const { throw Error(path_, problem); }
  bool at_end() const { return pos_ == bytes_.size(); }
  std::size_t remaining() const { return bytes_.size() - pos_; }

 private:
  std::filesystem::path path_;
  std::string_view bytes_;
  std::size_t pos_ = 0;
};

}  // namespace

FeatureSet ParseFeatureSet(const std::string& name) {
  if (name == "all") return FeatureSet::kAll;
  if (name == "image") return FeatureSet::kImage;
  if (name == "3d") return FeatureSet::k3d;
  throw Error("unknown feature set '" + name + "' (all, image, 3d)");
}

std::string FeatureSetName(FeatureSet set) {
  switch (set) {
    case FeatureSet::kImage:
      return "image";
    case FeatureSet::k3d:
      return "3d";
    default:
      return "all";
  }
}

float PairwiseWeights::Weight(float colour_distance, float metric_distance) const {
  return colour_weight * std::exp(-colour_distance / colour_scale) +
         metric_weight * std::exp(-metric_distance / metric_scale);
}

void PairwiseWeights::Check() const {
  if (!(colour_weight >= 0) || !(metric_weight >= 0) || !std::isfinite(colour_weight) ||
      !std::isfinite(metric_weight)) {
    throw Error("pairwise weights must be finite and >= 0");
  }
  if (!(colour_scale > 0) || !(metric_scale > 0)) throw Error("pairwise scales must be > 0");
}

void NormalisedKnnPosterior(std::span<const int> neighbour_counts,
                            std::span<const std::int64_t> class_counts, int k,
                            std::span<float> posterior) {
  SEMAP_CHECK(neighbour_counts.size() == class_counts.size() &&
              posterior.size() == class_counts.size());
  std::int64_t total = 0;
  for (std::int64_t c : class_counts) total += c;
  double sum = 0;
  std::vector<double> ratio(class_counts.size(), 0.0);
  for (std::size_t l = 0; l < class_counts.size(); ++l) {
    if (class_counts[l] == 0) continue;
    const double f = neighbour_counts[l] + kEpsilon;
    const double f_not = (k - neighbour_counts[l]) + kEpsilon;
    const double big_f = static_cast<double>(class_counts[l]);
    // A class holding every sample has F' = 0; count it as one sample so the ratio stays finite.
    const double big_f_not = std::max<double>(1.0, static_cast<double>(total - class_counts[l]));
    ratio[l] = (f * big_f_not) / (f_not * big_f);
    sum += ratio[l];
  }
  for (std::size_t l = 0; l < class_counts.size(); ++l) {
    posterior[l] = sum > 0 ? static_cast<float>(ratio[l] / sum) : 0.0F;
  }
}

// nanoflann's dataset adaptor over the normalised, dimension-selected samples (row-major).
struct KnnClassifier::Index {
  struct Cloud {
    std::vector<float> data;
    int dims = 0;
    std::size_t kdtree_get_point_count() const { return data.size() / dims; }
    float kdtree_get_pt(std::size_t i, std::size_t d) const { return data[i * dims + d]; }
    template <class Box>
    bool kdtree_get_bbox(Box&) const {
      return false;
    }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud>,
                                                   Cloud, -1, std::uint32_t>;
  Cloud cloud;
  std::unique_ptr<Tree> tree;
};

KnnClassifier::KnnClassifier(const RecursiveModel& model, float approximation)
    : model_(model), approximation_(approximation), index_(std::make_unique<Index>()) {
  if (model.samples.empty()) throw Error("the recursive model has no training samples");
  if (model.k < 1 || model.k > kMaxK) throw Error("k-NN needs k in [1, 64]");
  if (!(approximation >= 0) || !std::isfinite(approximation)) {
    throw Error("k-NN approximation must be finite and >= 0");
  }
  for (int d = 0; d < kFeatureDims; ++d) {
    const bool image = d < kImageFeatureDims;
    if (model.feature_set == FeatureSet::kAll ||
        (model.feature_set == FeatureSet::kImage) == image) {
      dims_.push_back(d);
    }
  }
  const std::size_t n = model.samples.size();
  for (int d : dims_) {
    double sum = 0, sum_sq = 0;
    for (const FeatureVector& f : model.samples) {
      sum += f[d];
      sum_sq += double(f[d]) * f[d];
    }
    const double mean = sum / n;
    const double sd = std::sqrt(std::max(0.0, sum_sq / n - mean * mean));
    mean_.push_back(static_cast<float>(mean));
    inv_std_.push_back(sd > 1e-9 ? static_cast<float>(1.0 / sd) : 0.0F);
  }
  Index::Cloud& cloud = index_->cloud;
  cloud.dims = static_cast<int>(dims_.size());
  cloud.data.reserve(n * dims_.size());
  for (const FeatureVector& f : model.samples) {
    for (std::size_t k = 0; k < dims_.size(); ++k) {
      cloud.data.push_back((f[dims_[k]] - mean_[k]) * inv_std_[k]);
    }
  }
  index_->tree = std::make_unique<Index::Tree>(cloud.dims, cloud,
                                               nanoflann::KDTreeSingleIndexAdaptorParams(10));
  index_->tree->buildIndex();
}

KnnClassifier::~KnnClassifier() = default;

int KnnClassifier::Neighbours(const FeatureVector& feature, std::span<std::uint32_t> ids,
                              std::span<float> squared_distances) const {
  float query[kFeatureDims];
  for (std::size_t k = 0; k < dims_.size(); ++k) {
    query[k] = (feature[dims_[k]] - mean_[k]) * inv_std_[k];
  }
  const int k = std::min<int>(model_.k, static_cast<int>(model_.samples.size()));
  SEMAP_CHECK(ids.size() >= static_cast<std::size_t>(k) &&
              squared_distances.size() >= static_cast<std::size_t>(k));
  nanoflann::KNNResultSet<float, std::uint32_t> result(k);
  result.init(ids.data(), squared_distances.data());
  // The first argument (a check count) is ignored by nanoflann.
  index_->tree->findNeighbors(result, query, nanoflann::SearchParams(0, approximation_));
  return static_cast<int>(result.size());
}

void KnnClassifier::Posterior(const FeatureVector& feature, std::span<float> posterior) const {
  std::uint32_t ids[kMaxK];
  float dist[kMaxK];
  const int found = Neighbours(feature, ids, dist);
  std::vector<int> counts(model_.num_labels, 0);
  for (int i = 0; i < found; ++i) ++counts[model_.labels[ids[i]]];
  NormalisedKnnPosterior(counts, model_.class_counts, found, posterior);
}

void RecursiveModel::Save(const std::filesystem::path& path) const {
  pairwise.Check();
  SEMAP_CHECK(samples.size() == labels.size() &&
              class_counts.size() == static_cast<std::size_t>(num_labels));
  std::string out(kMagic, sizeof(kMagic));
  Put(out, kVersion);
  Put(out, static_cast<std::uint32_t>(label_set.size()));
  out += label_set;
  Put(out, static_cast<std::uint32_t>(num_labels));
  Put(out, static_cast<std::uint32_t>(kFeatureDims));
  Put(out, static_cast<std::uint8_t>(feature_set));
  Put(out, static_cast<std::uint32_t>(k));
  Put(out, pairwise);
  for (std::int64_t c : class_counts) Put(out, c);
  Put(out, static_cast<std::uint64_t>(samples.size()));
  for (const FeatureVector& f : samples) Put(out, f);
  out.append(reinterpret_cast<const char*>(labels.data()), labels.size());
  Put(out, Fnv1a(out));
  WriteFileAtomically(path, [&](std::ostream& os) { os.write(out.data(), out.size()); });
}

RecursiveModel RecursiveModel::Load(const std::filesystem::path& path) {
  const std::string bytes = ReadFileBytes(path);
  Reader in(path, bytes);
  char magic[sizeof(kMagic)];
  in.Read(magic, sizeof(magic), "header");
  if (std::memcmp(magic, kMagic, sizeof(kMagic)) != 0) {
    in.Fail("not a Semap recursive labeller model (bad magic)");
  }
  const auto version = in.Get<std::uint32_t>("header");
  if (version != kVersion) {
    in.Fail("recursive model version " + std::to_string(version) + "; this build reads version " +
            std::to_string(kVersion));
  }
  RecursiveModel m;
  const auto name_size = in.Get<std::uint32_t>("header");
  if (name_size > 256) in.Fail("label set name of " + std::to_string(name_size) + " bytes");
  m.label_set.resize(name_size);
  in.Read(m.label_set.data(), name_size, "header");
  if (!LabelSet::Exists(m.label_set)) {
    in.Fail("names the label set '" + m.label_set + "', which is not one of Semap's");
  }
  m.num_labels = static_cast<int>(in.Get<std::uint32_t>("header"));
  if (m.num_labels < 1 || m.num_labels > 255) in.Fail("bad label count");
  if (in.Get<std::uint32_t>("header") != kFeatureDims) in.Fail("feature dimension is not 21");
  const auto set = in.Get<std::uint8_t>("header");
  if (set > 2) in.Fail("unknown feature set " + std::to_string(set));
  m.feature_set = static_cast<FeatureSet>(set);
  m.k = static_cast<int>(in.Get<std::uint32_t>("header"));
  if (m.k < 1 || m.k > kMaxK) in.Fail("k = " + std::to_string(m.k) + " outside [1, 64]");
  m.pairwise = in.Get<PairwiseWeights>("header");
  try {
    m.pairwise.Check();
  } catch (const Error& e) {
    in.Fail(e.what());
  }
  m.class_counts.resize(m.num_labels);
  for (auto& c : m.class_counts) c = in.Get<std::int64_t>("class counts");
  const auto n = in.Get<std::uint64_t>("header");
  // Each sample is its features and its label; the checksum follows them.
  const std::size_t sample_bytes = sizeof(FeatureVector) + 1;
  if (in.remaining() < sizeof(std::uint64_t) ||
      n > (in.remaining() - sizeof(std::uint64_t)) / sample_bytes) {
    in.Fail("truncated: " + std::to_string(n) + " samples claimed, " +
            std::to_string(in.remaining()) + " bytes left");
  }
  m.samples.resize(n);
  for (auto& f : m.samples) {
    f = in.Get<FeatureVector>("samples");
    if (!std::all_of(f.begin(), f.end(), [](float v) { return std::isfinite(v); })) {
      in.Fail("a sample's feature is not finite");
    }
  }
  m.labels.resize(n);
  in.Read(m.labels.data(), n, "labels");
  const std::size_t body = bytes.size() - in.remaining();
  if (in.Get<std::uint64_t>("checksum") != Fnv1a(std::string_view(bytes).substr(0, body))) {
    in.Fail("corrupt (checksum mismatch)");
  }
  if (!in.at_end()) in.Fail("trailing bytes after the checksum");
  std::vector<std::int64_t> counts(m.num_labels, 0);
  for (std::uint8_t l : m.labels) {
    if (l >= m.num_labels) in.Fail("sample label " + std::to_string(l) + " out of range");
    ++counts[l];
  }
  if (counts != m.class_counts) in.Fail("class counts disagree with the sample labels");
  return m;
}

}  // namespace semap
