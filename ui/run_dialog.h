#pragma once
// Pipeline > Run: what a run will do, shown before it starts (ui/workspace/stage_runner.h
// RunPreview): the options the project was made with and each stage's fate, with the stages
// whose results would be replaced called out. For a bare dataset it asks where the project
// goes (a folder that does not exist yet is made); a project without a label model can be
// given one, so that the labels and the stages that need them run too.

#include <QDialog>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "ui/workspace/stage_runner.h"

class QCheckBox;
class QLineEdit;
class QPlainTextEdit;
class QPushButton;

namespace semap::ui {

class RunDialog : public QDialog {
  Q_OBJECT

 public:
  /// `project`: the open project (fixed), or nullopt for a bare dataset (the user chooses).
  RunDialog(std::filesystem::path dataset, std::optional<std::filesystem::path> project,
            std::vector<std::string> stages, QWidget* parent = nullptr);

  /// The run as the dialog shows it; nullopt while the fields do not make a run.
  const std::optional<RunPreview>& preview() const { return preview_; }
  QLineEdit* folder_edit() const { return folder_; }
  QLineEdit* model_edit() const { return model_; }
  QCheckBox* force_check() const { return force_; }
  QPushButton* run_button() const { return run_; }
  QString text() const;

 private:
  /// Recomputes the preview from the fields.
  void Update();

  std::filesystem::path dataset_;
  std::optional<Dataset> data_;  ///< read once: the preview is recomputed on every keystroke
  std::string data_error_;
  std::vector<std::string> stages_;
  std::optional<RunPreview> preview_;
  QLineEdit* folder_ = nullptr;
  QLineEdit* model_ = nullptr;
  QCheckBox* force_ = nullptr;
  QPlainTextEdit* text_ = nullptr;
  QPushButton* run_ = nullptr;
};

}  // namespace semap::ui
