#pragma once
// Runs pipeline stages in a background thread for the GUI: progress, log lines and the outcome
// arrive as queued signals, Cancel() stops the run at the next progress step. Errors become a
// message in Finished(), never an exception in the GUI thread.

#include <QObject>
#include <QString>
#include <QStringList>
#include <memory>

class QThread;

namespace semap {
class Progress;
}

namespace semap::ui {

class StageRunner : public QObject {
  Q_OBJECT

 public:
  explicit StageRunner(QObject* parent = nullptr);
  /// Cancels a run in progress and waits for it.
  ~StageRunner() override;

  bool running() const;
  /// Runs `stages` (empty: all) of `semap run`'s default pipeline on `dataset` into `project`.
  /// Ignored while a run is in progress.
  void Start(const QString& dataset, const QString& project, const QStringList& stages,
             bool given_poses);
  void Cancel();

 signals:
  void ProgressChanged(const QString& stage, qint64 done, qint64 total);
  void LogLine(const QString& line);
  /// `ok` false: failed or cancelled, `message` says which and why.
  void Finished(bool ok, const QString& message);

 private:
  QThread* thread_ = nullptr;
  std::shared_ptr<Progress> progress_;
};

}  // namespace semap::ui
