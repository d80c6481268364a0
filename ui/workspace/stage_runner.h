#pragma once
// Runs pipeline stages in a background thread for the GUI: progress, log lines and the outcome
// arrive as queued signals, Cancel() stops the run at the next progress step. Errors become a
// message in Finished(), never an exception in the GUI thread. A project is re-run with the
// options its stages recorded (PipelineConfig::FromProject), so nothing it holds is redone or
// replaced by results made with other options.

#include <QObject>
#include <QString>
#include <QStringList>
#include <memory>
#include <optional>

#include "pipeline/pipeline.h"
#include "pipeline/pipeline_config.h"

class QThread;

namespace semap {
class Progress;
}  // namespace semap

namespace semap::ui {

struct RunPreview;

class StageRunner : public QObject {
  Q_OBJECT

 public:
  explicit StageRunner(QObject* parent = nullptr);
  /// Cancels a run in progress and waits for it.
  ~StageRunner() override;

  bool running() const;
  /// Runs `stages` (empty: all) of the default pipeline on `dataset` into `project`, with
  /// `config`; ignored while a run is in progress.
  void Start(const QString& dataset, const QString& project, const QStringList& stages,
             const PipelineConfig& config);
  /// Runs what `preview` shows.
  void Start(const RunPreview& preview);
  void Cancel();
  /// Waits for the run to end (tests, closing).
  void Wait();
  /// The last finished run's summary (which stages ran and which were reused).
  const std::optional<PipelineSummary>& summary() const { return summary_; }

 signals:
  void ProgressChanged(const QString& stage, qint64 done, qint64 total);
  void LogLine(const QString& line);
  /// `ok` false: failed or cancelled, `message` says which and why.
  void Finished(bool ok, const QString& message);

 private:
  QThread* thread_ = nullptr;
  void Launch(const std::string& dataset, const std::string& project, PipelineOptions options,
              PipelineConfig config);

  std::shared_ptr<Progress> progress_;
  std::optional<PipelineSummary> summary_;
};

/// The config to run `project` with: its recorded one when it is a project, else the defaults.
/// Throws semap::Error naming the manifest when the recorded options disagree.
PipelineConfig ProjectRunConfig(const std::filesystem::path& project);

/// What a run from the viewer will do, shown to the user before it starts: the options it runs
/// with and each stage's fate (run, reuse, replace, not run).
struct RunPreview {
  std::filesystem::path dataset, project;
  PipelineConfig config;
  bool recorded = false;  ///< `config` is the project's recorded one (else the defaults)
  PipelineOptions options;
  std::vector<StagePlan> plan;

  /// The headline options and one line per stage.
  std::string Describe() const;
  /// Stages that will run over outputs made with other inputs or options.
  std::vector<std::string> Replaced() const;
  bool NothingToRun() const;
};

/// The preview of running `stages` (empty: all) of `dataset` into `project` (a project, or a
/// folder to create) with the project's recorded options; `label_model` (when not empty) adds
/// the labels stage to a project that has none, `force` re-runs the named stages. Throws
/// semap::Error naming the file (manifest, model) or the unknown stage.
RunPreview PreviewRun(const Dataset& dataset, const std::filesystem::path& project,
                      const std::vector<std::string>& stages, bool force,
                      const std::string& label_model = {});

}  // namespace semap::ui
