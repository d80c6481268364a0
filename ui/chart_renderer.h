#pragma once
// Draws a report chart (ui/workspace/report.h) with VTK's charts module, offscreen: lines,
// points and bars on labelled axes with a legend, bars by category, and heat maps with their
// colour scale. The report's PNGs and the viewer's Charts dock. Needs an X server, as all of
// VTK's rendering here (run under xvfb-run -a).

#include <opencv2/core/mat.hpp>

#include "ui/workspace/report.h"

namespace semap::ui {

/// The chart as a BGR image of `size`. Throws semap::Error when there is no X server, for a
/// size outside 16x16..8192x8192, or for a chart whose data do not fit its kind.
cv::Mat RenderChart(const report::Chart& chart, cv::Size size);

}  // namespace semap::ui
