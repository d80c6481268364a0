#pragma once
// The label palette: one row per class with its colour swatch and id.

#include <QListWidget>

#include "core/label_set.h"

namespace semap::ui {

class Legend : public QListWidget {
  Q_OBJECT

 public:
  explicit Legend(QWidget* parent = nullptr);
  void SetLabels(const LabelSet& labels);
};

}  // namespace semap::ui
