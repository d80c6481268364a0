#include "ui/run_dialog.h"

#include <QCheckBox>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QVBoxLayout>

#include "core/error.h"

namespace semap::ui {

namespace {

// A line edit with a "..." button that fills it from a file dialog.
QWidget* WithBrowse(QLineEdit* edit, const std::function<QString()>& choose) {
  auto* row = new QWidget;
  auto* layout = new QHBoxLayout(row);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(edit, 1);
  auto* browse = new QPushButton("...");
  browse->setEnabled(!edit->isReadOnly());
  QObject::connect(browse, &QPushButton::clicked, edit, [edit, choose] {
    const QString path = choose();
    if (!path.isEmpty()) edit->setText(path);
  });
  layout->addWidget(browse);
  return row;
}

}  // namespace

RunDialog::RunDialog(std::filesystem::path dataset, std::optional<std::filesystem::path> project,
                     std::vector<std::string> stages, QWidget* parent)
    : QDialog(parent), dataset_(std::move(dataset)), stages_(std::move(stages)) {
  setWindowTitle(stages_.empty() ? "Run all stages" : "Run " + QString::fromStdString(stages_[0]));
  setObjectName("run_dialog");
  try {
    data_ = Dataset::Open(dataset_);
  } catch (const std::exception& e) {
    data_error_ = e.what();
  }
  folder_ = new QLineEdit;
  folder_->setObjectName("project_folder");
  if (project) {
    folder_->setText(QString::fromStdString(project->string()));
    folder_->setReadOnly(true);
  } else {
    // Beside the dataset by default; a folder that does not exist yet is made.
    const std::filesystem::path absolute = std::filesystem::absolute(dataset_).lexically_normal();
    const std::filesystem::path name =
        absolute.has_filename() ? absolute.filename() : absolute.parent_path().filename();
    folder_->setText(
        QString::fromStdString((absolute.parent_path() / (name.string() + "-semap")).string()));
    folder_->setToolTip("the project folder to write; a new folder is made");
  }
  model_ = new QLineEdit;
  model_->setObjectName("label_model");
  model_->setPlaceholderText("none: the semantic stages use the ground truth");
  model_->setToolTip("a segmentation model (semap train) to label the frames with");
  force_ = new QCheckBox("run again even when up to date");
  force_->setEnabled(!stages_.empty());
  force_->setToolTip("re-runs the chosen stage (and what follows it, next time)");
  text_ = new QPlainTextEdit;
  text_->setReadOnly(true);
  text_->setMinimumSize(560, 260);

  auto* form = new QFormLayout;
  form->addRow("dataset", new QLabel(QString::fromStdString(dataset_.string())));
  form->addRow("project", WithBrowse(folder_, [this] {
                 return QFileDialog::getSaveFileName(this, "Project folder to write",
                                                     folder_->text(), {}, nullptr,
                                                     QFileDialog::ShowDirsOnly);
               }));
  form->addRow("label model", WithBrowse(model_, [this] {
                 return QFileDialog::getOpenFileName(this, "Label model", {},
                                                     "Segmentation models (*.semapseg)");
               }));
  form->addRow("", force_);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Cancel);
  run_ = buttons->addButton("Run", QDialogButtonBox::AcceptRole);
  run_->setObjectName("run");
  run_->setMinimumWidth(run_->fontMetrics().horizontalAdvance("Run and replace") + 32);
  connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  auto* layout = new QVBoxLayout(this);
  layout->addLayout(form);
  layout->addWidget(text_, 1);
  layout->addWidget(buttons);
  connect(folder_, &QLineEdit::textChanged, this, &RunDialog::Update);
  connect(model_, &QLineEdit::textChanged, this, &RunDialog::Update);
  connect(force_, &QCheckBox::toggled, this, &RunDialog::Update);
  Update();
}

QString RunDialog::text() const { return text_->toPlainText(); }

void RunDialog::Update() {
  preview_.reset();
  const QString folder = folder_->text().trimmed();
  if (folder.isEmpty()) {
    text_->setPlainText("Choose the project folder to write.");
    run_->setEnabled(false);
    return;
  }
  try {
    if (!data_) throw Error(data_error_);
    preview_ = PreviewRun(*data_, folder.toStdString(), stages_, force_->isChecked(),
                          model_->text().trimmed().toStdString());
  } catch (const std::exception& e) {
    text_->setPlainText("Cannot run: " + QString::fromStdString(e.what()));
    run_->setEnabled(false);
    return;
  }
  // A model the project already has is shown, not asked for.
  const bool has_model = preview_->recorded && !preview_->config.label_model.empty() &&
                         model_->text().trimmed().isEmpty();
  model_->setEnabled(!has_model);
  QString text = QString::fromStdString(preview_->Describe());
  const std::vector<std::string> replaced = preview_->Replaced();
  if (preview_->NothingToRun()) text += "\nEverything asked for is up to date: nothing to run.";
  run_->setEnabled(!preview_->NothingToRun());
  run_->setText(replaced.empty() ? "Run" : "Run and replace");
  text_->setPlainText(text);
}

}  // namespace semap::ui
