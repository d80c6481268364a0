// Hand labelling's speed as a person meets it (docs/annotation.md): on a KITTI frame (1241x376,
// ../shared/data/kitti-mini) and a CamVid image (480x360), each run through the real workspace,
// session and labelling view under Xvfb:
//  - a brush stroke's segment from the mouse event to the pixels on screen (tool, patch, command,
//    recomposing the changed pixels, the partial repaint);
//  - the superpixels of a frame at the three scales (the background job's work);
//  - one superpixel fill, one polygon fill, a flood fill of the whole frame;
//  - undo and redo of that flood, saving the frame;
//  - the undo history's memory after 200 brush dabs and after 200 mixed operations.
// Needs an X server:  xvfb-run -a -s "-screen 0 1920x1080x24"
// build/release/bench/semap_bench_annotation Prints JSON.

#include <unistd.h>

#include <QApplication>
#include <QWindow>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "core/error.h"
#include "io/image_io.h"
#include "ui/label_view.h"
#include "ui/workspace/workspace.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using semap::LabelOp;
using semap::ui::ImageInput;

double Ms(Clock::time_point since) {
  return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
}

nlohmann::json Stats(std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  auto at = [&](double q) {
    return ms[std::min(ms.size() - 1, static_cast<size_t>(q * ms.size()))];
  };
  return {{"median_ms", at(0.5)}, {"p95_ms", at(0.95)}, {"max_ms", ms.back()}, {"n", ms.size()}};
}

nlohmann::json BenchImage(const cv::Mat& bgr, const std::string& name, const fs::path& work) {
  const fs::path folder = work / name / "images";
  semap::WriteImage(folder / (name + ".png"), bgr);
  semap::ui::Workspace workspace;
  workspace.SetSynchronous(true);
  workspace.Open(folder);
  semap::ui::AnnotationSetup setup =
      semap::ui::MakeAnnotationSetup(folder, "camvid11", "empty", work / name / "project");
  setup.autosave_ms = 0;
  workspace.StartAnnotation(std::move(setup));
  semap::ui::AnnotationSession& session = *workspace.annotation();
  semap::ui::LabelView view(workspace);
  view.resize(1400, 520);
  view.show();
  // Until the window is on the screen: only then do paints reach it.
  const auto shown = Clock::now();
  while ((view.windowHandle() == nullptr || !view.windowHandle()->isExposed()) &&
         Ms(shown) < 5000) {
    QApplication::processEvents();
  }
  if (!view.windowHandle()->isExposed()) throw semap::Error("the view never showed (no X server?)");
  for (int i = 0; i < 20; ++i) QApplication::processEvents();
  nlohmann::json result = {{"image", name},
                           {"size", std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows)}};

  // The superpixels at the three scales, as the background job computes them.
  auto start = Clock::now();
  for (int s = 0; s < semap::kNumSuperpixelScales; ++s) {
    semap::ComputeSuperpixels(
        bgr, semap::AnnotationSuperpixelOptions(static_cast<semap::SuperpixelScale>(s)));
  }
  result["superpixels_three_scales_ms"] = Ms(start);
  for (int s = 0; s < semap::kNumSuperpixelScales; ++s) {
    session.Superpixels(static_cast<semap::SuperpixelScale>(s));  // the job's own, ready
  }

  // Brush strokes: every mouse move to pixels on screen.
  semap::ui::BrushTool brush(workspace, semap::ui::BrushTool::Mode::kPaint);
  workspace.label_tools().radius = 10;
  std::vector<double> segments;
  std::mt19937 rng(1);
  for (int stroke = 0; stroke < 10; ++stroke) {
    session.SetLabel(static_cast<int>(rng() % 11));
    ImageInput input;
    input.pixel = cv::Point2d(20 + rng() % (bgr.cols - 200), 20 + rng() % (bgr.rows - 40));
    brush.OnImage(input);
    input.type = ImageInput::Type::kMove;
    for (int step = 0; step < 40; ++step) {
      input.pixel.x += 4;
      input.pixel.y += (step % 10 < 5) ? 1 : -1;
      start = Clock::now();
      brush.OnImage(input);
      QApplication::processEvents();  // the partial repaint of the changed pixels
      segments.push_back(Ms(start));
    }
    input.type = ImageInput::Type::kRelease;
    brush.OnImage(input);
  }
  result["brush_segment_to_screen"] = Stats(segments);
  // The upper bound: the whole view repainted after a segment (Qt paints only the changed
  // pixels' rectangle above).
  std::vector<double> full;
  for (int i = 0; i < 20; ++i) {
    start = Clock::now();
    view.repaint();
    full.push_back(Ms(start));
  }
  result["full_view_repaint"] = Stats(full);

  std::vector<double> fills;
  for (int i = 0; i < 30; ++i) {
    LabelOp op;
    op.kind = LabelOp::Kind::kSuperpixel;
    op.points = {cv::Point2d(rng() % bgr.cols, rng() % bgr.rows)};
    op.label = static_cast<int>(rng() % 11);
    start = Clock::now();
    session.Apply(op);
    QApplication::processEvents();
    fills.push_back(Ms(start));
  }
  result["superpixel_fill"] = Stats(fills);
  std::vector<double> polygons;
  for (int i = 0; i < 10; ++i) {
    LabelOp op;
    op.kind = LabelOp::Kind::kPolygon;
    const double cx = bgr.cols / 2.0, cy = bgr.rows / 2.0, r = bgr.rows / 3.0;
    for (int k = 0; k < 8; ++k) {
      op.points.emplace_back(cx + r * std::cos(k * M_PI / 4 + i),
                             cy + r * std::sin(k * M_PI / 4 + i));
    }
    op.label = i % 11;
    start = Clock::now();
    session.Apply(op);
    QApplication::processEvents();
    polygons.push_back(Ms(start));
  }
  result["polygon_fill"] = Stats(polygons);

  // A flood of the whole frame: erase everything first, then flood the void.
  LabelOp erase_all;
  erase_all.kind = LabelOp::Kind::kPolygon;
  erase_all.points = {{-0.5, -0.5},
                      {bgr.cols - 0.5, -0.5},
                      {bgr.cols - 0.5, bgr.rows - 0.5},
                      {-0.5, bgr.rows - 0.5}};
  erase_all.label = 11;  // camvid11's void
  session.Apply(erase_all);
  LabelOp flood;
  flood.kind = LabelOp::Kind::kFlood;
  flood.points = {{bgr.cols / 2.0, bgr.rows / 2.0}};
  flood.label = 3;
  // Where the time goes: the pixel set, the patches, the command, the screen.
  start = Clock::now();
  const semap::PixelSet flooded =
      semap::FloodPixels(session.annotation().labels, {bgr.cols / 2, bgr.rows / 2});
  const double set_ms = Ms(start);
  start = Clock::now();
  const semap::ImagePatch patch = semap::ImagePatch::Fill(session.annotation().labels, flooded, 3);
  const double patch_ms = Ms(start);
  start = Clock::now();
  session.Apply(flood);
  const double apply_ms = Ms(start);
  const auto screen = Clock::now();
  QApplication::processEvents();
  result["flood_whole_frame_ms"] = apply_ms + Ms(screen);
  result["flood_parts_ms"] = {{"pixel_set", set_ms},
                              {"one_patch", patch_ms},
                              {"apply_with_redraw_scheduled", apply_ms},
                              {"screen", Ms(screen)}};
  result["flood_pixels"] = bgr.cols * bgr.rows;
  start = Clock::now();
  session.Undo();
  QApplication::processEvents();
  result["undo_flood_ms"] = Ms(start);
  start = Clock::now();
  session.Redo();
  QApplication::processEvents();
  result["redo_flood_ms"] = Ms(start);
  start = Clock::now();
  if (!session.Save()) throw semap::Error("the bench could not save");
  result["save_ms"] = Ms(start);
  result["history_steps_after_the_above"] = session.history().undo_count();
  result["history_kb_after_the_above"] = session.history().bytes() / 1024.0;

  return result;
}

// The undo history's memory after 200 operations on a frame of `bgr`'s size.
nlohmann::json HistoryMemory(const cv::Mat& bgr, const std::string& name, const fs::path& work) {
  const fs::path folder = work / (name + "_memory") / "images";
  semap::WriteImage(folder / (name + ".png"), bgr);
  semap::ui::AnnotationSetup setup = semap::ui::MakeAnnotationSetup(
      folder, "camvid11", "empty", work / (name + "_memory") / "project");
  setup.autosave_ms = 0;
  nlohmann::json result;
  for (const bool mixed : {false, true}) {
    semap::ui::AnnotationSession session(setup);
    session.Open(0);
    std::mt19937 rng(2);
    for (int i = 0; i < 200; ++i) {
      LabelOp op;
      op.label = static_cast<int>(rng() % 11);
      op.points = {cv::Point2d(rng() % bgr.cols, rng() % bgr.rows)};
      op.radius = 10;
      if (mixed) {
        const int kind = i % 4;
        if (kind == 1) {
          op.kind = LabelOp::Kind::kSuperpixel;
        } else if (kind == 2) {
          op.kind = LabelOp::Kind::kPolygon;
          const cv::Point2d c = op.points[0];
          op.points = {c, c + cv::Point2d(60, 0), c + cv::Point2d(60, 40), c + cv::Point2d(0, 40)};
        } else if (kind == 3) {
          op.kind = LabelOp::Kind::kFlood;
        }
      }
      session.Apply(op);
    }
    result[mixed ? "mixed_200" : "dabs_200"] = {{"steps", session.history().undo_count()},
                                                {"kb", session.history().bytes() / 1024.0}};
    session.DiscardChanges();
  }
  result["one_image_pair_kb"] = bgr.total() * 3 / 1024.0;  // labels + instances of one frame
  return result;
}

}  // namespace

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  try {
    // Run from the repository root (SEMAP_SHARED_DATA overrides ../shared/data).
    const char* env = std::getenv("SEMAP_SHARED_DATA");
    const fs::path data = env != nullptr ? env : "../shared/data";
    const fs::path work =
        fs::temp_directory_path() / ("semap-bench-annotation-" + std::to_string(getpid()));
    std::vector<std::pair<std::string, cv::Mat>> images;
    const fs::path kitti = data / "kitti-mini/image_0/000000.png";
    const fs::path camvid = data / "camvid/val/0016E5_07959.png";
    if (fs::exists(kitti)) {
      cv::Mat bgr;
      cv::cvtColor(semap::ReadImage(kitti, semap::ImageMode::kGray), bgr, cv::COLOR_GRAY2BGR);
      images.emplace_back("kitti_000000", bgr);
    }
    if (fs::exists(camvid))
      images.emplace_back("camvid_0016E5_07959",
                          semap::ReadImage(camvid, semap::ImageMode::kColor));
    if (images.empty()) {
      std::fprintf(stderr, "../shared/data is absent: benchmarking a generated 1241x376 image\n");
      cv::Mat bgr(376, 1241, CV_8UC3);
      cv::randu(bgr, 0, 255);
      cv::GaussianBlur(bgr, bgr, {15, 15}, 5);
      images.emplace_back("generated", bgr);
    }
    nlohmann::json results = nlohmann::json::array();
    for (const auto& [name, bgr] : images) {
      nlohmann::json r = BenchImage(bgr, name, work);
      r["history_memory"] = HistoryMemory(bgr, name, work);
      results.push_back(r);
    }
    std::error_code ec;
    fs::remove_all(work, ec);
    std::printf("%s\n", results.dump(2).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "semap_bench_annotation: %s\n", e.what());
    return 1;
  }
  return 0;
}
