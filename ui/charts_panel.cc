#include "ui/charts_panel.h"

#include <QComboBox>
#include <QLabel>
#include <QTimer>
#include <QVBoxLayout>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "ui/chart_renderer.h"

namespace semap::ui {

ChartsPanel::ChartsPanel(Workspace& workspace, QWidget* parent)
    : QWidget(parent), workspace_(workspace) {
  auto* layout = new QVBoxLayout(this);
  chooser_ = new QComboBox;
  chooser_->setToolTip("the project's figures (the page of `semap report`)");
  canvas_ = new QLabel("open a project to see its charts");
  canvas_->setAlignment(Qt::AlignCenter);
  canvas_->setMinimumSize(200, 140);
  canvas_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Ignored);
  layout->addWidget(chooser_);
  layout->addWidget(canvas_, 1);
  redraw_timer_ = new QTimer(this);
  redraw_timer_->setSingleShot(true);
  redraw_timer_->setInterval(30);
  connect(redraw_timer_, &QTimer::timeout, this, [this] { Redraw(); });
  connect(chooser_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this] { Redraw(); });
  connect(&workspace_, &Workspace::Opened, this, [this] {
    stale_ = true;
    if (isVisible()) Reload();
  });
  connect(&workspace_, &Workspace::FrameChanged, this, [this] {
    const int i = chooser_->currentIndex();
    if (i >= 0 && i < static_cast<int>(charts_.size()) && !charts_[i].frame_x.empty()) {
      ScheduleRedraw();
    }
  });
}

void ChartsPanel::Reload() {
  stale_ = false;
  charts_.clear();
  canvas_->clear();  // not the previous project's picture
  const QSignalBlocker block(chooser_);
  chooser_->clear();
  const SceneModel& model = workspace_.model();
  if (model.project_dir()) {
    try {
      report::ReportOptions options;
      options.pictures = false;
      const report::Report r = report::BuildReport(model, {}, options, NullProgress());
      for (const report::Section& s : r.sections) {
        for (const report::Chart& c : s.charts) {
          charts_.push_back(c);
          chooser_->addItem(QString::fromStdString(s.title + ": " + c.title));
        }
      }
    } catch (const std::exception& e) {  // a slot must not throw
      canvas_->setText(QString("no charts: ") + e.what());
    }
  } else {
    canvas_->setText("charts need a project (semap run)");
  }
  // The trajectory first when there is one: it follows the timeline.
  int first = 0;
  for (size_t i = 0; i < charts_.size(); ++i) {
    if (!charts_[i].frame_x.empty()) {
      first = static_cast<int>(i);
      break;
    }
  }
  if (charts_.empty()) {
    shown_ = {};
    picture_ = {};
    if (canvas_->text().isEmpty()) canvas_->setText("the project has no charts yet");
    return;
  }
  chooser_->setCurrentIndex(first);
  Redraw();
}

void ChartsPanel::Redraw() {
  const int i = chooser_->currentIndex();
  if (!isVisible() || i < 0 || i >= static_cast<int>(charts_.size())) {
    shown_ = {};
    return;
  }
  shown_ = report::MarkFrame(charts_[i], workspace_.current_frame());
  const cv::Size size(std::max(canvas_->width(), 200), std::max(canvas_->height(), 140));
  try {
    cv::Mat rgb;
    cv::cvtColor(RenderChart(shown_, size), rgb, cv::COLOR_BGR2RGB);
    picture_ =
        QImage(rgb.data, rgb.cols, rgb.rows, static_cast<int>(rgb.step), QImage::Format_RGB888)
            .copy();
    canvas_->setPixmap(QPixmap::fromImage(picture_));
  } catch (const std::exception& e) {  // a slot must not throw
    canvas_->setText(QString("cannot draw the chart: ") + e.what());
  }
}

void ChartsPanel::ScheduleRedraw() { redraw_timer_->start(); }

void ChartsPanel::resizeEvent(QResizeEvent* event) {
  QWidget::resizeEvent(event);
  ScheduleRedraw();
}

void ChartsPanel::showEvent(QShowEvent* event) {
  QWidget::showEvent(event);
  if (stale_) {
    Reload();
  } else {
    Redraw();
  }
}

}  // namespace semap::ui
