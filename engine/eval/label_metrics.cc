#include "eval/label_metrics.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <limits>
#include <opencv2/core.hpp>

#include "core/error.h"

namespace semap {
namespace {

nlohmann::json OrNull(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

std::string Percent(const std::optional<double>& v) {
  if (!v) return "-";
  std::array<char, 32> buffer{};
  std::snprintf(buffer.data(), buffer.size(), "%.1f", 100 * *v);
  return buffer.data();
}

std::string SizeText(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

void CheckIndexImage(const cv::Mat& m, const char* what, const std::string& frame) {
  const int depth = m.depth();
  if (m.empty() || m.channels() != 1 || (depth != CV_8U && depth != CV_16U && depth != CV_32S)) {
    throw Error(frame, std::string("the ") + what +
                           " must be a non-empty single-channel label index image (8-bit, "
                           "16-bit or 32-bit integer), found " +
                           std::to_string(m.channels()) + " channels of depth " +
                           std::to_string(m.elemSize1() * 8) + " bit");
  }
}

}  // namespace

ConfusionMatrix::ConfusionMatrix(const LabelSet& labels)
    : label_set_(labels.name()),
      num_classes_(labels.num_classes()),
      void_id_(labels.has_void() ? labels.void_id() : -1),
      counts_(static_cast<size_t>(num_classes_) * (num_classes_ + 1), 0) {
  for (const Label& l : labels.classes()) class_names_.push_back(l.name);
}

void ConfusionMatrix::Add(const cv::Mat& gt, const cv::Mat& pred, const std::string& frame) {
  CheckIndexImage(gt, "ground truth", frame);
  CheckIndexImage(pred, "prediction", frame);
  if (gt.size() != pred.size()) {
    throw Error(frame,
                "ground truth is " + SizeText(gt) + " but the prediction is " + SizeText(pred));
  }
  // The 8-bit path counts (gt, pred) byte pairs in a 256x256 histogram with 32-bit bins.
  if (gt.type() == CV_8UC1 && pred.type() == CV_8UC1 &&
      gt.total() < std::numeric_limits<uint32_t>::max()) {
    AddBytes(gt, pred, frame);
  } else {
    AddIndexed(gt, pred, frame);
  }
  frames_.push_back(frame);
}

void ConfusionMatrix::AddBytes(const cv::Mat& gt, const cv::Mat& pred, const std::string& frame) {
  // A flat histogram over byte pairs and one fold into the matrix afterwards keeps the inner
  // loop branch-free: about 0.25 ms for a 1241x376 frame (label_metrics_test.cc measures it).
  std::vector<uint32_t> histogram(256 * 256, 0);
  for (int r = 0; r < gt.rows; ++r) {
    const uint8_t* g = gt.ptr<uint8_t>(r);
    const uint8_t* p = pred.ptr<uint8_t>(r);
    for (int c = 0; c < gt.cols; ++c) ++histogram[(g[c] << 8) | p[c]];
  }
  const int columns = num_classes_ + 1;
  for (int g = 0; g < 256; ++g) {
    if (g == void_id_) continue;
    const uint32_t* row = histogram.data() + (g << 8);
    if (g >= num_classes_) {
      if (std::any_of(row, row + 256, [](uint32_t n) { return n != 0; })) {
        ThrowBadTruth(gt, g, frame);
      }
      continue;
    }
    int64_t* out = counts_.data() + static_cast<size_t>(g) * columns;
    for (int p = 0; p < 256; ++p) out[std::min(p, num_classes_)] += row[p];
  }
}

void ConfusionMatrix::AddIndexed(const cv::Mat& gt, const cv::Mat& pred, const std::string& frame) {
  cv::Mat g32, p32;
  gt.convertTo(g32, CV_32S);
  pred.convertTo(p32, CV_32S);
  const int columns = num_classes_ + 1;
  for (int r = 0; r < g32.rows; ++r) {
    const int32_t* g = g32.ptr<int32_t>(r);
    const int32_t* p = p32.ptr<int32_t>(r);
    for (int c = 0; c < g32.cols; ++c) {
      if (g[c] == void_id_) continue;
      if (g[c] < 0 || g[c] >= num_classes_) ThrowBadTruth(g32, g[c], frame);
      const int column = p[c] >= 0 && p[c] < num_classes_ ? p[c] : num_classes_;
      ++counts_[static_cast<size_t>(g[c]) * columns + column];
    }
  }
}

void ConfusionMatrix::ThrowBadTruth(const cv::Mat& gt, int id, const std::string& frame) const {
  cv::Mat g32;
  gt.convertTo(g32, CV_32S);
  cv::Point at(-1, -1);
  for (int r = 0; r < g32.rows && at.x < 0; ++r) {
    const int32_t* row = g32.ptr<int32_t>(r);
    for (int c = 0; c < g32.cols; ++c) {
      if (row[c] == id) {
        at = {c, r};
        break;
      }
    }
  }
  throw Error(frame, "ground-truth pixel (x=" + std::to_string(at.x) +
                         ", y=" + std::to_string(at.y) + ") has label id " + std::to_string(id) +
                         ", neither a class nor the void label of label set '" + label_set_ + "'");
}

void ConfusionMatrix::Merge(const ConfusionMatrix& other) {
  SEMAP_CHECK(other.label_set_ == label_set_ && other.num_classes_ == num_classes_)
      << "merging confusion matrices of label sets " << label_set_ << " and " << other.label_set_;
  for (size_t i = 0; i < counts_.size(); ++i) counts_[i] += other.counts_[i];
  frames_.insert(frames_.end(), other.frames_.begin(), other.frames_.end());
}

std::vector<ClassLabelMetrics> ConfusionMatrix::PerClass() const {
  std::vector<ClassLabelMetrics> out(num_classes_);
  for (int c = 0; c < num_classes_; ++c) {
    ClassLabelMetrics& m = out[c];
    m.name = class_names_[c];
    m.true_positives = count(c, c);
    for (int k = 0; k <= num_classes_; ++k) m.gt_pixels += count(c, k);
    for (int k = 0; k < num_classes_; ++k) m.predicted_pixels += count(k, c);
    const int64_t tp = m.true_positives;
    const int64_t union_pixels = m.gt_pixels + m.predicted_pixels - tp;
    if (m.gt_pixels > 0) m.recall = static_cast<double>(tp) / m.gt_pixels;
    if (m.predicted_pixels > 0) m.precision = static_cast<double>(tp) / m.predicted_pixels;
    if (union_pixels > 0) m.iou = static_cast<double>(tp) / union_pixels;
  }
  return out;
}

LabelMetricsSummary ConfusionMatrix::Summary() const {
  LabelMetricsSummary s;
  s.frames = static_cast<int>(frames_.size());
  int64_t correct = 0;
  for (int c = 0; c < num_classes_; ++c) {
    correct += count(c, c);
    s.unlabelled += count(c, num_classes_);
    for (int k = 0; k <= num_classes_; ++k) s.pixels += count(c, k);
  }
  double recall_sum = 0, iou_sum = 0;
  for (const ClassLabelMetrics& m : PerClass()) {
    if (m.recall) recall_sum += *m.recall, ++s.recall_classes;
    if (m.iou) iou_sum += *m.iou, ++s.iou_classes;
  }
  if (s.pixels > 0) s.global_accuracy = static_cast<double>(correct) / s.pixels;
  if (s.recall_classes > 0) s.class_average_recall = recall_sum / s.recall_classes;
  if (s.iou_classes > 0) s.mean_iou = iou_sum / s.iou_classes;
  return s;
}

nlohmann::json ConfusionMatrix::ToJson() const {
  nlohmann::json counts = nlohmann::json::array();
  for (int g = 0; g < num_classes_; ++g) {
    nlohmann::json row = nlohmann::json::array();
    for (int p = 0; p <= num_classes_; ++p) row.push_back(count(g, p));
    counts.push_back(std::move(row));
  }
  nlohmann::json columns = class_names_;
  columns.push_back("unlabelled");
  nlohmann::json per_class = nlohmann::json::object();
  for (const ClassLabelMetrics& m : PerClass()) {
    per_class[m.name] = {
        {"gt_pixels", m.gt_pixels},           {"predicted_pixels", m.predicted_pixels},
        {"true_positives", m.true_positives}, {"recall", OrNull(m.recall)},
        {"precision", OrNull(m.precision)},   {"iou", OrNull(m.iou)}};
  }
  const LabelMetricsSummary s = Summary();
  return {{"label_set", label_set_},
          {"void_id", void_id_ >= 0 ? nlohmann::json(void_id_) : nlohmann::json(nullptr)},
          {"classes", class_names_},
          {"matrix", {{"rows", "ground truth"}, {"columns", columns}, {"counts", counts}}},
          {"per_class", per_class},
          {"summary",
           {{"pixels", s.pixels},
            {"unlabelled", s.unlabelled},
            {"global_accuracy", s.global_accuracy},
            {"class_average_recall", s.class_average_recall},
            {"mean_iou", s.mean_iou},
            {"recall_classes", s.recall_classes},
            {"iou_classes", s.iou_classes},
            {"frames", s.frames}}},
          {"frames", frames_}};
}

ConfusionMatrix ConfusionMatrix::FromJson(
    const nlohmann::json& j, const LabelSet& labels, const std::string& file,
    const std::function<std::string(const std::string&)>& rename) {
  ConfusionMatrix m(labels);
  try {
    if (j.at("label_set").get<std::string>() != m.label_set_) {
      throw Error(file, "a confusion matrix of label set " + j["label_set"].get<std::string>() +
                            ", not " + m.label_set_);
    }
    const nlohmann::json& counts = j.at("matrix").at("counts");
    if (!counts.is_array() || static_cast<int>(counts.size()) != m.num_classes_) {
      throw Error(file, "the confusion matrix is not one row per class of " + m.label_set_);
    }
    for (int g = 0; g < m.num_classes_; ++g) {
      if (!counts[g].is_array() || static_cast<int>(counts[g].size()) != m.num_classes_ + 1) {
        throw Error(file, "row " + std::to_string(g) + " of the confusion matrix is not " +
                              std::to_string(m.num_classes_ + 1) + " counts");
      }
      for (int p = 0; p <= m.num_classes_; ++p) {
        m.counts_[g * (m.num_classes_ + 1) + p] = counts[g][p].get<int64_t>();
      }
    }
    for (const nlohmann::json& frame : j.at("frames")) {
      m.frames_.push_back(rename(frame.get<std::string>()));
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(file, std::string("malformed confusion matrix: ") + e.what());
  }
  return m;
}

std::string ConfusionMatrix::ToTable() const {
  std::string out;
  std::array<char, 160> line{};
  std::snprintf(line.data(), line.size(), "%-16s %12s %8s %10s %7s\n", "class", "gt pixels",
                "recall%", "precision%", "IoU%");
  out += line.data();
  for (const ClassLabelMetrics& m : PerClass()) {
    std::snprintf(line.data(), line.size(), "%-16s %12lld %8s %10s %7s\n", m.name.c_str(),
                  static_cast<long long>(m.gt_pixels), Percent(m.recall).c_str(),
                  Percent(m.precision).c_str(), Percent(m.iou).c_str());
    out += line.data();
  }
  const LabelMetricsSummary s = Summary();
  std::snprintf(line.data(), line.size(),
                "global accuracy %.2f %%, class-average recall %.2f %%, mean IoU %.2f %% "
                "(%d frames, %lld px, %lld unlabelled)\n",
                100 * s.global_accuracy, 100 * s.class_average_recall, 100 * s.mean_iou, s.frames,
                static_cast<long long>(s.pixels), static_cast<long long>(s.unlabelled));
  out += line.data();
  return out;
}

std::string SummaryTable(const std::vector<std::pair<std::string, const ConfusionMatrix*>>& rows) {
  if (rows.empty()) return "";
  std::string out;
  std::array<char, 64> cell{};
  out += "                 frames  global  class-av  mIoU  | recall%";
  const std::vector<ClassLabelMetrics> first = rows.front().second->PerClass();
  for (const ClassLabelMetrics& m : first) {
    std::snprintf(cell.data(), cell.size(), " %6.6s", m.name.c_str());
    out += cell.data();
  }
  out += "\n";
  for (const auto& [name, matrix] : rows) {
    const LabelMetricsSummary s = matrix->Summary();
    std::snprintf(cell.data(), cell.size(), "%-16.16s %7d %6.1f %% %6.1f %% %5.1f  |        ",
                  name.c_str(), s.frames, 100 * s.global_accuracy, 100 * s.class_average_recall,
                  100 * s.mean_iou);
    out += cell.data();
    for (const ClassLabelMetrics& m : matrix->PerClass()) {
      std::snprintf(cell.data(), cell.size(), " %6s", Percent(m.recall).c_str());
      out += cell.data();
    }
    out += "\n";
  }
  return out;
}

}  // namespace semap
