#include "ui/chart_renderer.h"

#include <vtkAxis.h>
#include <vtkChartHistogram2D.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkColorTransferFunction.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotBar.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "ui/offscreen_window.h"

namespace semap::ui {

namespace {

using report::Chart;
using report::Series;

constexpr int kFontSize = 14;

void StyleAxis(vtkAxis* axis, const std::string& title) {
  axis->SetTitle(title);
  axis->GetTitleProperties()->SetFontSize(kFontSize);
  axis->GetTitleProperties()->BoldOff();
  axis->GetLabelProperties()->SetFontSize(kFontSize - 2);
  axis->GetGridPen()->SetColor(225, 225, 225);
}

// Names at positions 0..n-1 of `axis`, turned upright when they are many.
void CategoryTicks(vtkAxis* axis, const std::vector<std::string>& names) {
  vtkNew<vtkDoubleArray> positions;
  vtkNew<vtkStringArray> labels;
  for (size_t i = 0; i < names.size(); ++i) {
    positions->InsertNextValue(static_cast<double>(i));
    labels->InsertNextValue(names[i]);
  }
  axis->SetCustomTickPositions(positions, labels);
  if (names.size() > 5) {
    axis->GetLabelProperties()->SetOrientation(90);
    axis->GetLabelProperties()->SetJustificationToRight();
    axis->GetLabelProperties()->SetVerticalJustificationToCentered();
  }
}

void AddSeries(vtkChartXY& chart, const Series& s, const std::vector<double>& x) {
  if (s.y.size() != x.size()) {
    throw Error("chart series \"" + s.name + "\": " + std::to_string(x.size()) + " x but " +
                std::to_string(s.y.size()) + " y");
  }
  if (x.empty()) return;
  vtkNew<vtkTable> table;
  vtkNew<vtkDoubleArray> xs, ys;
  xs->SetName("x");
  ys->SetName(s.name.c_str());
  for (size_t i = 0; i < x.size(); ++i) {
    xs->InsertNextValue(x[i]);
    ys->InsertNextValue(s.y[i]);
  }
  table->AddColumn(xs);
  table->AddColumn(ys);
  vtkNew<vtkDoubleArray> bar_index;  // with bar_colors: each bar's entry in a table of colours
  vtkNew<vtkLookupTable> bar_colors;
  const bool per_bar = s.style == Series::Style::kBars && s.bar_colors.size() == x.size();
  if (per_bar) {
    bar_index->SetName("bar");
    bar_colors->SetNumberOfTableValues(static_cast<vtkIdType>(x.size()));
    for (size_t i = 0; i < x.size(); ++i) {
      bar_index->InsertNextValue(static_cast<double>(i));
      const Rgb& c = s.bar_colors[i];
      bar_colors->SetTableValue(static_cast<vtkIdType>(i), c[0] / 255.0, c[1] / 255.0, c[2] / 255.0,
                                1.0);
    }
    bar_colors->SetTableRange(0, std::max<double>(1, static_cast<double>(x.size()) - 1));
    table->AddColumn(bar_index);
  }
  const int type = s.style == Series::Style::kBars     ? vtkChart::BAR
                   : s.style == Series::Style::kPoints ? vtkChart::POINTS
                                                       : vtkChart::LINE;
  vtkPlot* plot = chart.AddPlot(type);
  plot->SetInputData(table, 0, 1);
  plot->SetColor(s.color[0], s.color[1], s.color[2], 255);
  plot->SetWidth(s.style == Series::Style::kPoints ? 4 * s.width : s.width);
  plot->SetLabel(s.name);
  if (per_bar) {
    auto* bars = vtkPlotBar::SafeDownCast(plot);
    bars->SetLookupTable(bar_colors);
    bars->SelectColorArray("bar");
    bars->ScalarVisibilityOn();
  }
}

struct Extent {
  double min_x = std::numeric_limits<double>::infinity(), max_x = -min_x;
  double min_y = min_x, max_y = -min_x;
  void Add(double x, double y) {
    min_x = std::min(min_x, x), max_x = std::max(max_x, x);
    min_y = std::min(min_y, y), max_y = std::max(max_y, y);
  }
  bool empty() const { return !(max_x >= min_x); }
};

Extent ExtentOf(const Chart& chart) {
  Extent e;
  for (const Series& s : chart.series) {
    for (size_t i = 0; i < s.y.size() && i < s.x.size(); ++i) e.Add(s.x[i], s.y[i]);
  }
  return e;
}

// Equal scales on both axes: the shorter side of the data grows to the plot's aspect ratio.
void EqualAxes(vtkChartXY& chart, const Extent& e, cv::Size size) {
  // The plot area, less the axes' and title's margins (at least a sliver at tiny sizes).
  const double plot_w = std::max(size.width - 110.0, 10.0);
  const double plot_h = std::max(size.height - 100.0, 10.0);
  double w = std::max(e.max_x - e.min_x, 1.0), h = std::max(e.max_y - e.min_y, 1.0);
  const double per_pixel = 1.08 * std::max(w / plot_w, h / plot_h);
  w = per_pixel * plot_w, h = per_pixel * plot_h;
  const double cx = (e.min_x + e.max_x) / 2, cy = (e.min_y + e.max_y) / 2;
  for (const auto& [axis, c, half] :
       {std::tuple{vtkAxis::BOTTOM, cx, w / 2}, std::tuple{vtkAxis::LEFT, cy, h / 2}}) {
    chart.GetAxis(axis)->SetBehavior(vtkAxis::FIXED);
    chart.GetAxis(axis)->SetRange(c - half, c + half);
  }
}

// The plot's title, axes and legend.
void Decorate(vtkChartXY& chart, const Chart& spec) {
  chart.SetTitle(spec.title);
  chart.GetTitleProperties()->SetFontSize(kFontSize + 2);
  StyleAxis(chart.GetAxis(vtkAxis::BOTTOM), spec.x_label);
  StyleAxis(chart.GetAxis(vtkAxis::LEFT), spec.y_label);
  const bool heat_map = spec.kind == Chart::Kind::kHeatMap;
  const bool legend = heat_map || spec.series.size() > 1;  // a heat map's is its colour scale
  chart.SetShowLegend(legend);
  if (legend && !heat_map) {
    chart.GetLegend()->GetLabelProperties()->SetFontSize(kFontSize - 2);
    chart.GetLegend()->SetHorizontalAlignment(vtkChartLegend::RIGHT);
    chart.GetLegend()->SetVerticalAlignment(vtkChartLegend::TOP);
  }
}

void FillXY(vtkChartXY& chart, const Chart& spec, cv::Size size) {
  for (const Series& s : spec.series) AddSeries(chart, s, s.x);
  const Extent e = ExtentOf(spec);
  if (spec.equal_axes && !e.empty()) {
    EqualAxes(chart, e, size);
  } else if (!e.empty() && e.min_y >= 0) {  // shares, errors, times: from zero
    chart.GetAxis(vtkAxis::LEFT)->SetBehavior(vtkAxis::FIXED);
    chart.GetAxis(vtkAxis::LEFT)->SetRange(0, 1.08 * std::max(e.max_y, 1e-9));
  }
}

void FillCategories(vtkChartXY& chart, const Chart& spec) {
  std::vector<double> x(spec.categories.size());
  for (size_t i = 0; i < x.size(); ++i) x[i] = static_cast<double>(i);
  double top = 0;
  for (const Series& s : spec.series) {
    AddSeries(chart, s, x);
    for (double y : s.y) top = std::max(top, y);
  }
  chart.SetBarWidthFraction(0.8F);
  vtkAxis* bottom = chart.GetAxis(vtkAxis::BOTTOM);
  bottom->SetBehavior(vtkAxis::FIXED);
  bottom->SetRange(-0.6, static_cast<double>(x.size()) - 0.4);
  CategoryTicks(bottom, spec.categories);
  chart.GetAxis(vtkAxis::LEFT)->SetBehavior(vtkAxis::FIXED);
  chart.GetAxis(vtkAxis::LEFT)->SetRange(0, 1.08 * std::max(top, 1e-9));
}

// Rows top to bottom, columns left to right, from white (0) to dark blue (1).
void FillHeatMap(vtkChartHistogram2D& chart, const Chart& spec) {
  const int k = static_cast<int>(spec.categories.size());
  if (k == 0 || spec.cells.size() != static_cast<size_t>(k) * k) {
    throw Error("heat map \"" + spec.title + "\": " + std::to_string(spec.cells.size()) +
                " cells for " + std::to_string(k) + " classes");
  }
  // The plot draws pixel i over [origin + i, origin + i + 1] (unit spacing): this origin
  // centres cell i on its class's tick at i.
  vtkNew<vtkImageData> image;
  image->SetExtent(0, k - 1, 0, k - 1, 0, 0);
  image->SetOrigin(-0.5, -0.5, 0);
  image->SetSpacing(1, 1, 1);
  image->AllocateScalars(VTK_DOUBLE, 1);
  for (int row = 0; row < k; ++row) {
    for (int col = 0; col < k; ++col) {
      *static_cast<double*>(image->GetScalarPointer(col, k - 1 - row, 0)) =
          spec.cells[static_cast<size_t>(row) * k + col];
    }
  }
  chart.SetInputData(image);
  vtkNew<vtkColorTransferFunction> colors;
  colors->AddRGBPoint(0.0, 1.0, 1.0, 1.0);
  colors->AddRGBPoint(0.2, 0.62, 0.79, 0.88);
  colors->AddRGBPoint(1.0, 0.03, 0.19, 0.42);
  chart.SetTransferFunction(colors);
  std::vector<std::string> rows(spec.categories.rbegin(), spec.categories.rend());
  CategoryTicks(chart.GetAxis(vtkAxis::BOTTOM), spec.categories);
  CategoryTicks(chart.GetAxis(vtkAxis::LEFT), rows);
  chart.GetAxis(vtkAxis::LEFT)->GetLabelProperties()->SetOrientation(0);
  chart.GetAxis(vtkAxis::LEFT)->GetLabelProperties()->SetJustificationToRight();
  for (const int axis : {vtkAxis::BOTTOM, vtkAxis::LEFT}) {
    chart.GetAxis(axis)->SetBehavior(vtkAxis::FIXED);
    chart.GetAxis(axis)->SetRange(-0.5, k - 0.5);
    chart.GetAxis(axis)->SetGridVisible(false);
  }
}

}  // namespace

cv::Mat RenderChart(const Chart& spec, cv::Size size) {
  RequireXServer();
  CheckRenderSize(size);
  vtkNew<vtkContextView> view;
  view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
  vtkRenderWindow* window = view->GetRenderWindow();
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);  // identical pixels run to run for the render tests
  window->SetSize(size.width, size.height);
  if (spec.kind == Chart::Kind::kHeatMap) {
    vtkNew<vtkChartHistogram2D> chart;
    FillHeatMap(*chart, spec);
    Decorate(*chart, spec);
    view->GetScene()->AddItem(chart);
    window->Render();
    return ReadWindowPixels(window, size);
  }
  vtkNew<vtkChartXY> chart;
  if (spec.kind == Chart::Kind::kCategories) {
    FillCategories(*chart, spec);
  } else {
    FillXY(*chart, spec, size);
  }
  Decorate(*chart, spec);
  view->GetScene()->AddItem(chart);
  window->Render();
  return ReadWindowPixels(window, size);
}

}  // namespace semap::ui
