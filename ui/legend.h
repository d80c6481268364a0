#pragma once
// The label palette: one row per class with its colour swatch and id; above it, while the mesh
// is coloured by confidence, the colour ramp of that colouring.

#include <QListWidget>

#include "core/label_set.h"

namespace semap::ui {

class Legend : public QListWidget {
  Q_OBJECT

 public:
  explicit Legend(QWidget* parent = nullptr);
  void SetLabels(const LabelSet& labels, bool confidence_ramp = false);
};

}  // namespace semap::ui
