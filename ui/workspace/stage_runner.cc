#include "ui/stage_runner.h"

#include <QThread>

#include "core/error.h"
#include "core/logging.h"
#include "core/progress.h"
#include "pipeline/default_pipeline.h"

namespace semap::ui {

StageRunner::StageRunner(QObject* parent) : QObject(parent) {}

StageRunner::~StageRunner() {
  if (thread_ != nullptr) {
    Cancel();
    thread_->wait();
  }
  SetLogSink(nullptr);
}

bool StageRunner::running() const { return thread_ != nullptr && thread_->isRunning(); }

void StageRunner::Start(const QString& dataset, const QString& project, const QStringList& stages,
                        bool given_poses) {
  if (running()) return;
  if (thread_ != nullptr) thread_->deleteLater();
  progress_ = std::make_shared<Progress>([this](const ProgressEvent& e) {
    emit ProgressChanged(QString::fromStdString(e.stage), e.done, e.total);
  });
  SetLogSink([this](LogLevel level, const std::string& message) {
    static const char* kNames[] = {"debug", "info", "warning", "error"};
    emit LogLine(
        QString("[%1] %2").arg(kNames[static_cast<int>(level)], QString::fromStdString(message)));
  });
  std::shared_ptr<Progress> progress = progress_;
  const std::string dataset_path = dataset.toStdString(), project_path = project.toStdString();
  PipelineOptions options;
  for (const QString& s : stages) options.only.push_back(s.toStdString());
  thread_ = QThread::create([this, progress, dataset_path, project_path, options, given_poses] {
    try {
      emit LogLine(
          QString("running on %1 into %2")
              .arg(QString::fromStdString(dataset_path), QString::fromStdString(project_path)));
      PipelineConfig config;
      config.given_poses = given_poses;
      const Dataset data = Dataset::Open(dataset_path);
      const PipelineSummary summary =
          MakeDefaultPipeline(config).Run(data, project_path, options, *progress);
      emit LogLine(QString::fromStdString(summary.BriefReport()));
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
