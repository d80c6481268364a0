#pragma once
// The label palette: one row per class with its colour swatch and id; above it, while the mesh
// or the octree is coloured by confidence, the confidence ramp; with nothing labelled, a line on
// how to get labels instead.

#include <QListWidget>

#include "core/label_set.h"

namespace semap::ui {

class Legend : public QListWidget {
  Q_OBJECT

 public:
  explicit Legend(QWidget* parent = nullptr);
  /// The classes' swatches, below the confidence ramp (ConfidenceColor) titled `ramp` when it
  /// is not empty; without `labelled` layers a line on how to get labels instead of the classes.
  void SetLabels(const LabelSet& labels, const QString& ramp = {}, bool labelled = true);
};

}  // namespace semap::ui
