#include "ui/report_command.h"

#include <cstdio>

#include "core/error.h"
#include "core/progress.h"
#include "io/image_io.h"
#include "ui/chart_renderer.h"
#include "ui/offscreen_window.h"
#include "ui/render_command.h"
#include "ui/workspace/report.h"

namespace semap::ui {
namespace fs = std::filesystem;

namespace {

RenderRequest RequestOf(const report::Shot& shot, const ReportRequest& report) {
  RenderRequest r;
  r.project = report.project;
  r.view = shot.view;
  r.coloring = shot.coloring;
  r.mesh = shot.mesh;
  r.frame = shot.frame;
  r.overlay = shot.overlay;
  r.source = shot.source;
  r.side_by_side = shot.side_by_side;
  r.width = report.width;
  r.height = report.height;
  r.out = report.out / shot.file;
  return r;
}

}  // namespace

void RunReport(const ReportRequest& request, Progress& progress) {
  RequireXServer();  // before any work: every chart and view needs it
  const SceneModel model = SceneModel::Open(request.project);
  report::ReportOptions options;
  options.frame = request.frame;
  report::Report report = report::BuildReport(model, request.out, options, progress);
  int pictures = 0;
  for (report::Section& s : report.sections) {
    pictures += static_cast<int>(s.charts.size() + (request.views ? s.shots.size() : 0));
  }
  progress.BeginStage("report: pictures", pictures);
  for (report::Section& s : report.sections) {
    std::vector<report::Chart> drawn_charts;
    for (const report::Chart& chart : s.charts) {
      progress.ThrowIfCancelled();
      try {
        WriteImage(request.out / report::ChartFile(chart),
                   RenderChart(chart, {request.width, request.height}));
        drawn_charts.push_back(chart);
      } catch (const Cancelled&) {
        throw;
      } catch (const Error& e) {
        s.note +=
            (s.note.empty() ? "" : " ") + std::string("No chart ") + chart.id + ": " + e.what();
      }
      progress.Advance();
    }
    s.charts = std::move(drawn_charts);
    if (!request.views) {
      s.shots.clear();
      continue;
    }
    std::vector<report::Shot> drawn;
    for (const report::Shot& shot : s.shots) {
      progress.ThrowIfCancelled();
      try {
        RunRender(RequestOf(shot, request));
        drawn.push_back(shot);
      } catch (const Error& e) {
        s.note +=
            (s.note.empty() ? "" : " ") + std::string("No view ") + shot.file + ": " + e.what();
      }
      progress.Advance();
    }
    s.shots = std::move(drawn);
  }
  progress.EndStage();
  report::WriteReportHtml(report, request.out);
  std::printf("report: %s (%zu sections, %zu pictures)\n",
              (request.out / "index.html").string().c_str(), report.sections.size(),
              report::ReportLinks(report).size());
}

}  // namespace semap::ui
