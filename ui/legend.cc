#include "ui/legend.h"

#include <QPixmap>

#include "ui/workspace/mesh_coloring.h"

namespace semap::ui {

Legend::Legend(QWidget* parent) : QListWidget(parent) {
  setSelectionMode(QAbstractItemView::NoSelection);
  setIconSize(QSize(18, 18));
}

void Legend::SetLabels(const LabelSet& labels, const QString& ramp, bool labelled) {
  clear();
  if (!labelled) {
    auto* note = new QListWidgetItem(
        "Nothing is labelled here yet: run the pipeline with a label model (Pipeline > Run), "
        "or label frames by hand (Label > Label these frames).");
    note->setFlags(Qt::ItemIsEnabled);
    addItem(note);
    setWordWrap(true);
    return;
  }
  if (!ramp.isEmpty()) {
    addItem(ramp);
    for (int i = 10; i >= 0; i -= 2) {
      const Rgb c = ConfidenceColor(i / 10.0);
      QPixmap swatch(18, 18);
      swatch.fill(QColor(c[0], c[1], c[2]));
      addItem(new QListWidgetItem(QIcon(swatch), QString("%1").arg(i / 10.0, 0, 'f', 1)));
    }
    addItem("classes:");
  }
  std::vector<Label> rows = labels.classes();
  if (labels.has_void()) rows.push_back(labels.at(labels.void_id()));
  for (const Label& label : rows) {
    QPixmap swatch(18, 18);
    swatch.fill(QColor(label.color[0], label.color[1], label.color[2]));
    addItem(new QListWidgetItem(
        QIcon(swatch), QString("%1  %2").arg(label.id).arg(QString::fromStdString(label.name))));
  }
}

}  // namespace semap::ui
