#include "ui/legend.h"

#include <QPixmap>

namespace semap::ui {

Legend::Legend(QWidget* parent) : QListWidget(parent) {
  setSelectionMode(QAbstractItemView::NoSelection);
  setIconSize(QSize(18, 18));
}

void Legend::SetLabels(const LabelSet& labels) {
  clear();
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
