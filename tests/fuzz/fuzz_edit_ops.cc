// libFuzzer target: the labelling ops of annotation scripts and journals (edit/label_ops.h,
// edit/mesh_ops.h). The input is one op's JSON or a list of them; each op that reads and checks
// is computed on a small frame, as a script would run it.
#include <opencv2/core.hpp>

#include "edit/label_ops.h"
#include "edit/mesh_ops.h"
#include "fuzz_support.h"

namespace {

// A 64x48 frame: superpixels in 8x8 blocks, a prediction of road everywhere.
class Inputs : public semap::LabelOpInputs {
 public:
  Inputs() : superpixels_(48, 64, CV_32SC1), prediction_(48, 64, CV_8UC1, cv::Scalar(3)) {
    for (int y = 0; y < 48; ++y) {
      for (int x = 0; x < 64; ++x) superpixels_.at<int>(y, x) = (y / 8) * 8 + x / 8;
    }
  }
  const cv::Mat& Superpixels(semap::SuperpixelScale /*scale*/) override { return superpixels_; }
  const cv::Mat* Source(const std::string& name) override {
    return name == "prediction" ? &prediction_ : nullptr;
  }

 private:
  cv::Mat superpixels_, prediction_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const semap::LabelSet labels = semap::LabelSet::Load("camvid11");
  const auto json = semap::fuzz::ParseJson(data, size);
  if (!json) return 0;
  const nlohmann::json ops = json->is_array() ? *json : nlohmann::json::array({*json});
  semap::FrameAnnotation frame{cv::Mat(48, 64, CV_8UC1, cv::Scalar(labels.void_id())),
                               cv::Mat(48, 64, CV_16UC1, cv::Scalar(0))};
  Inputs inputs;
  for (const nlohmann::json& j : ops) {
    semap::fuzz::Expecting([&] {
      const semap::LabelOp op = semap::LabelOp::FromJson(j, "ops.json");
      op.Check(frame.labels.size(), labels, "ops.json");
      semap::ComputeEdit(frame, op, labels, inputs);
    });
    semap::fuzz::Expecting(
        [&] { semap::MeshOp::FromJson(j, "ops.json").Check(100, labels, "ops.json"); });
  }
  return 0;
}
