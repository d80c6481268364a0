#include "ui/label_panel.h"

#include <QAction>
#include <QActionGroup>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMouseEvent>
#include <QPainter>
#include <QPixmap>
#include <QSlider>
#include <QToolBar>
#include <QVBoxLayout>

namespace semap::ui {

namespace {

struct ToolEntry {
  const char* name;
  const char* key;
};
constexpr ToolEntry kTools[] = {
    {"brush", "B"}, {"eraser", "E"},     {"polygon", "P"},      {"superpixel", "S"},
    {"flood", "F"}, {"eyedropper", "I"}, {"take (brush)", "T"}, {"take (polygon)", "Shift+T"}};

std::unique_ptr<Tool> MakeTool(Workspace& w, const QString& name) {
  if (name == "eraser") return std::make_unique<BrushTool>(w, BrushTool::Mode::kErase);
  if (name == "polygon") return std::make_unique<PolygonTool>(w, false);
  if (name == "superpixel") return std::make_unique<SuperpixelTool>(w);
  if (name == "flood") return std::make_unique<FloodTool>(w);
  if (name == "eyedropper") return std::make_unique<EyedropperTool>(w);
  if (name == "take (brush)") return std::make_unique<BrushTool>(w, BrushTool::Mode::kTake);
  if (name == "take (polygon)") return std::make_unique<PolygonTool>(w, true);
  return std::make_unique<BrushTool>(w, BrushTool::Mode::kPaint);
}

// The key of class `id` in the palette: 1..9, then 0 for the tenth.
QString HotKey(int id) {
  if (id < 9) return QString::number(id + 1);
  return id == 9 ? QString("0") : QString();
}

}  // namespace

LabelPanel::LabelPanel(Workspace& workspace, LabelView& view, QWidget* parent)
    : QWidget(parent), workspace_(workspace), view_(view) {
  auto* layout = new QVBoxLayout(this);
  toolbar_ = new QToolBar;
  toolbar_->setToolButtonStyle(Qt::ToolButtonTextOnly);
  tools_ = new QActionGroup(this);
  for (const ToolEntry& t : kTools) {
    QAction* action = toolbar_->addAction(t.name);
    action->setCheckable(true);
    action->setShortcut(QKeySequence(t.key));
    action->setToolTip(QString("%1 (%2)").arg(t.name, t.key));
    action->setData(QString(t.name));
    tools_->addAction(action);
  }
  connect(tools_, &QActionGroup::triggered, this,
          [this](QAction* action) { SetTool(action->data().toString()); });
  // Two rows of tool buttons: the dock is narrow.
  auto* tool_row = new QToolBar;
  tool_row->setToolButtonStyle(Qt::ToolButtonTextOnly);
  const QList<QAction*> actions = tools_->actions();
  for (int i = 4; i < actions.size(); ++i) {
    toolbar_->removeAction(actions[i]);
    tool_row->addAction(actions[i]);
  }
  layout->addWidget(toolbar_);
  layout->addWidget(tool_row);

  search_ = new QLineEdit;
  search_->setPlaceholderText("search classes");
  search_->setClearButtonEnabled(true);
  palette_ = new QListWidget;
  palette_->setIconSize({16, 16});
  layout->addWidget(search_);
  layout->addWidget(palette_, 1);
  connect(search_, &QLineEdit::textChanged, this, [this](const QString& text) {
    for (int i = 0; i < palette_->count(); ++i) {
      QListWidgetItem* item = palette_->item(i);
      item->setHidden(!item->text().contains(text, Qt::CaseInsensitive));
    }
  });
  connect(palette_, &QListWidget::itemClicked, this, [this](QListWidgetItem* item) {
    if (AnnotationSession* s = workspace_.annotation())
      s->SetLabel(item->data(Qt::UserRole).toInt());
  });

  auto* form = new QFormLayout;
  radius_ = new QDoubleSpinBox;
  radius_->setRange(LabelToolSettings::kMinRadius, LabelToolSettings::kMaxRadius);
  radius_->setDecimals(1);
  radius_->setSuffix(" px");
  radius_->setToolTip("brush radius: [ and ], or Shift + wheel");
  connect(radius_, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
          [this](double r) { workspace_.label_tools().radius = r; });
  protect_ = new QComboBox;
  protect_->addItems({"paint over anything", "paint over void only", "only over the class..."});
  protect_->setToolTip("protect other classes: paint only over void, or only over one class");
  connect(protect_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int i) {
    Protection& p = workspace_.label_tools().protection;
    p.mode = static_cast<Protection::Mode>(i);
    // "Only over one class": the class current when chosen.
    if (p.mode == Protection::Mode::kOnlyClass && workspace_.annotation() != nullptr) {
      p.label = workspace_.annotation()->label();
    }
    Refresh();
  });
  scale_ = new QComboBox;
  scale_->addItems({"fine", "medium", "coarse"});
  scale_->setCurrentIndex(1);
  scale_->setToolTip("size of the superpixels the superpixel tool fills");
  connect(scale_, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this](int i) { workspace_.label_tools().scale = static_cast<SuperpixelScale>(i); });
  source_ = new QComboBox;
  source_->addItems({"prediction", "gt"});
  source_->setToolTip("the labelling the \"take from\" tools copy");
  connect(source_, &QComboBox::currentTextChanged, this,
          [this](const QString& s) { workspace_.label_tools().take_source = s.toStdString(); });
  form->addRow("radius", radius_);
  form->addRow("protect", protect_);
  form->addRow("superpixels", scale_);
  form->addRow("take from", source_);
  opacity_ = new QSlider(Qt::Horizontal);
  opacity_->setRange(0, 100);
  outline_ = new QCheckBox("boundaries");
  instances_ = new QCheckBox("instances");
  disagreement_ = new QCheckBox("differs from prediction");
  opacity_->setToolTip("opacity of the labels over the image");
  outline_->setToolTip("draw the boundaries between labelled regions");
  instances_->setToolTip("colour each instance of a countable class apart");
  disagreement_->setToolTip("mark the pixels where the labels differ from the prediction");
  form->addRow("opacity", opacity_);
  form->addRow("", outline_);
  form->addRow("", instances_);
  form->addRow("", disagreement_);
  const auto view_option = [this] {
    LabelViewOptions o = view_.options();
    o.opacity = opacity_->value() / 100.0;
    o.outline = outline_->isChecked();
    o.instances = instances_->isChecked();
    o.disagreement = disagreement_->isChecked();
    view_.SetOptions(o);
  };
  connect(opacity_, &QSlider::valueChanged, this, view_option);
  for (QCheckBox* box : {outline_, instances_, disagreement_}) {
    connect(box, &QCheckBox::toggled, this, view_option);
  }
  layout->addLayout(form);
  state_ = new QLabel;
  state_->setWordWrap(true);
  layout->addWidget(state_);

  connect(&workspace_, &Workspace::AnnotationChanged, this, &LabelPanel::Rebuild);
  connect(&workspace_, &Workspace::FrameChanged, this, &LabelPanel::Refresh);
  Rebuild();
}

void LabelPanel::SelectTool(const QString& name) {
  for (QAction* action : tools_->actions()) {
    if (action->data().toString() == name) action->setChecked(true);
  }
  SetTool(name);
}

void LabelPanel::SetTool(const QString& name) {
  workspace_.SetTool(MakeTool(workspace_, name));
  view_.update();
  Refresh();
}

void LabelPanel::Rebuild() {
  palette_->clear();
  AnnotationSession* s = workspace_.annotation();
  setEnabled(s != nullptr);
  if (s == nullptr) return;
  const LabelSet& labels = s->labels();
  std::vector<Label> entries = labels.classes();
  if (labels.has_void()) entries.push_back(labels.at(labels.void_id()));
  for (const Label& label : entries) {
    QPixmap swatch(16, 16);
    swatch.fill(QColor(label.color[0], label.color[1], label.color[2]));
    const QString key = label.is_void ? "" : HotKey(label.id);
    auto* item = new QListWidgetItem(
        QIcon(swatch),
        QString("%1  %2%3%4")
            .arg(key.isEmpty() ? " " : key, QString::fromStdString(label.name),
                 label.countable ? "  (instances)" : "", label.is_void ? "  (eraser)" : ""));
    item->setData(Qt::UserRole, label.id);
    palette_->addItem(item);
  }
  connect(s, &AnnotationSession::LabelChanged, this, &LabelPanel::Refresh);
  // Queued: Changed comes from inside an edit, before the undo history counts it.
  connect(s, &AnnotationSession::Changed, this, &LabelPanel::Refresh, Qt::QueuedConnection);
  connect(s, &AnnotationSession::StatusChanged, this, &LabelPanel::Refresh);
  connect(s, &AnnotationSession::Saved, this, &LabelPanel::Refresh);
  SelectTool("brush");
}

void LabelPanel::Refresh() {
  AnnotationSession* s = workspace_.annotation();
  if (s == nullptr) return;
  for (int i = 0; i < palette_->count(); ++i) {
    QListWidgetItem* item = palette_->item(i);
    if (item->data(Qt::UserRole).toInt() == s->label()) palette_->setCurrentItem(item);
  }
  const LabelToolSettings& t = workspace_.label_tools();
  {
    const QSignalBlocker b1(radius_), b2(opacity_), b3(outline_), b4(instances_), b5(disagreement_),
        b6(protect_);
    radius_->setValue(t.radius);
    protect_->setCurrentIndex(static_cast<int>(t.protection.mode));
    opacity_->setValue(static_cast<int>(view_.options().opacity * 100));
    outline_->setChecked(view_.options().outline);
    instances_->setChecked(view_.options().instances);
    disagreement_->setChecked(view_.options().disagreement);
  }
  disagreement_->setEnabled(s->Source("prediction") != nullptr);
  const std::array<int, 3> counts = s->StatusCounts();
  const LabelSet& labels = s->labels();
  QString protect;
  if (t.protection.mode == Protection::Mode::kOnlyClass) {
    protect =
        QString(" (only over %1)").arg(QString::fromStdString(labels.at(t.protection.label).name));
  }
  state_->setText(
      QString("<b>%1</b>: %2%3<br>tool: %4, class: %5, instance %6<br>undo: %7 steps, %8 KB%9"
              "<br>frames: %10 done, %11 in progress, %12 empty")
          .arg(QString::fromStdString(s->frame_info(s->index()).stem),
               FrameStatusName(s->status(s->index())), s->dirty() ? ", unsaved" : ", saved",
               QString::fromStdString(workspace_.tool().name()),
               QString::fromStdString(labels.at(s->label()).name))
          .arg(s->instance())
          .arg(s->history().undo_count())
          .arg(s->history().bytes() / 1024)
          .arg(protect)
          .arg(counts[2])
          .arg(counts[1])
          .arg(counts[0]));
}

StatusStrip::StatusStrip(Workspace& workspace, QWidget* parent)
    : QWidget(parent), workspace_(workspace) {
  setFixedHeight(10);
  setToolTip("frames: grey empty, orange in progress, green done; click to go there");
  connect(&workspace_, &Workspace::AnnotationChanged, this, [this] {
    setVisible(workspace_.annotation() != nullptr);
    if (AnnotationSession* s = workspace_.annotation()) {
      connect(s, &AnnotationSession::StatusChanged, this, qOverload<>(&QWidget::update));
    }
  });
  connect(&workspace_, &Workspace::FrameChanged, this, qOverload<>(&QWidget::update));
  setVisible(false);
}

void StatusStrip::paintEvent(QPaintEvent*) {
  const AnnotationSession* s = workspace_.annotation();
  if (s == nullptr) return;
  QPainter painter(this);
  const int n = s->num_frames();
  const QColor colors[3] = {QColor(90, 92, 96), QColor(240, 150, 30), QColor(60, 190, 80)};
  for (int i = 0; i < n; ++i) {
    const int x0 = i * width() / n, x1 = std::max(x0 + 1, (i + 1) * width() / n);
    painter.fillRect(x0, 0, x1 - x0, height(), colors[static_cast<int>(s->status(i))]);
  }
  const int x = (s->index() * width() + width() / 2) / std::max(1, n);
  painter.fillRect(x - 1, 0, 3, height(), Qt::white);
}

void StatusStrip::mousePressEvent(QMouseEvent* event) {
  const AnnotationSession* s = workspace_.annotation();
  if (s == nullptr || width() <= 0) return;
  workspace_.SetFrame(event->pos().x() * s->num_frames() / width());
}

}  // namespace semap::ui
