#include "ui/workspace/stage_runner.h"

#include <QThread>

#include "core/error.h"
#include "core/logging.h"
#include "core/progress.h"
#include "pipeline/default_pipeline.h"

namespace semap::ui {

PipelineConfig ProjectRunConfig(const std::filesystem::path& project) {
  if (!Project::Exists(project)) return PipelineConfig{};
  return PipelineConfig::FromProject(Project::Open(project));
}

StageRunner::StageRunner(QObject* parent) : QObject(parent) {}

StageRunner::~StageRunner() {
  if (thread_ != nullptr) {
    Cancel();
    thread_->wait();
  }
  SetLogSink(nullptr);
}

bool StageRunner::running() const { return thread_ != nullptr && thread_->isRunning(); }

void StageRunner::Wait() {
  if (thread_ != nullptr) thread_->wait();
}

void StageRunner::Start(const QString& dataset, const QString& project, const QStringList& stages,
                        const PipelineConfig& config) {
  if (running()) return;
  if (thread_ != nullptr) thread_->deleteLater();
  summary_.reset();
  progress_ = std::make_shared<Progress>([this](const ProgressEvent& e) {
    emit ProgressChanged(QString::fromStdString(e.stage), e.done, e.total);
  });
  SetLogSink([this](LogLevel level, const std::string& message) {
    static constexpr const char* kNames[] = {"debug", "info", "warning", "error"};
    emit LogLine(
        QString("[%1] %2").arg(kNames[static_cast<int>(level)], QString::fromStdString(message)));
  });
  std::shared_ptr<Progress> progress = progress_;
  const std::string dataset_path = dataset.toStdString(), project_path = project.toStdString();
  PipelineOptions options;
  for (const QString& s : stages) options.only.push_back(s.toStdString());
  thread_ = QThread::create([this, progress, dataset_path, project_path, options, config] {
    try {
      emit LogLine(
          QString("running on %1 into %2")
              .arg(QString::fromStdString(dataset_path), QString::fromStdString(project_path)));
      const Dataset data = Dataset::Open(dataset_path);
      PipelineSummary summary =
          MakeDefaultPipeline(config).Run(data, project_path, options, *progress);
      emit LogLine(QString::fromStdString(summary.BriefReport()));
      summary_ = std::move(summary);
      emit Finished(true, "finished");
    } catch (const Cancelled&) {
      emit Finished(false, "cancelled");
    } catch (const std::exception& e) {  // Error, InternalError, bad_alloc: all become messages
      emit Finished(false, QString::fromStdString(e.what()));
    }
  });
  thread_->start();
}

void StageRunner::Cancel() {
  if (progress_) progress_->Cancel();
}

}  // namespace semap::ui
