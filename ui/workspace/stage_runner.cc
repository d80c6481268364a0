#include "ui/workspace/stage_runner.h"

#include <QThread>
#include <algorithm>
#include <sstream>

#include "core/error.h"
#include "core/logging.h"
#include "core/progress.h"
#include "pipeline/default_pipeline.h"

namespace semap::ui {

PipelineConfig ProjectRunConfig(const std::filesystem::path& project) {
  if (!Project::Exists(project)) return PipelineConfig{};
  return PipelineConfig::FromProject(Project::Open(project));
}

RunPreview PreviewRun(const Dataset& dataset, const std::filesystem::path& project,
                      const std::vector<std::string>& stages, bool force,
                      const std::string& label_model) {
  RunPreview preview;
  preview.dataset = dataset.root();
  preview.project = project;
  preview.recorded = Project::Exists(project);
  preview.config = ProjectRunConfig(project);
  if (!label_model.empty() && preview.config.label_model.empty()) {
    if (!std::filesystem::is_regular_file(label_model)) {
      throw Error(label_model, "no such label model (semap train writes one)");
    }
    preview.config.label_model = label_model;
  }
  preview.options.only = stages;
  preview.options.force = force;
  std::optional<Project> current;
  if (preview.recorded) current = Project::Open(project);
  preview.plan = MakeDefaultPipeline(preview.config)
                     .Plan(dataset, current ? &*current : nullptr, preview.options);
  return preview;
}

std::vector<std::string> RunPreview::Replaced() const {
  std::vector<std::string> names;
  for (const StagePlan& step : plan) {
    if (step.action == StagePlan::Action::kRun && step.replaces) names.push_back(step.name);
  }
  return names;
}

bool RunPreview::NothingToRun() const {
  return std::none_of(plan.begin(), plan.end(),
                      [](const StagePlan& step) { return step.action == StagePlan::Action::kRun; });
}

std::string RunPreview::Describe() const {
  std::ostringstream out;
  out << (recorded ? "With the options this project was made with:\n"
                   : "A new project, with the default options:\n");
  out << "  trajectory: " << (config.given_poses ? "the dataset's own poses" : "visual odometry")
      << "\n";
  out << "  depth: " << (config.gt_depth ? "the dataset's ground truth" : "stereo matching")
      << "\n";
  out << "  frame labels: "
      << (config.label_model.empty() ? "no label model (the semantic stages use the ground "
                                       "truth when the dataset has some, else are skipped)"
                                     : "the model " + config.label_model)
      << "\n";
  out << "  fusion voxel " << config.fusion.tsdf.voxel_m << " m, depth range "
      << config.fusion.tsdf.max_depth_m << " m; octree range " << config.octree.max_depth_m
      << " m\n";
  out << "Stages:\n";
  for (const StagePlan& step : plan) {
    out << "  " << step.name << ": ";
    switch (step.action) {
      case StagePlan::Action::kReuse:
        out << "up to date, kept";
        break;
      case StagePlan::Action::kRun:
        out << (step.replaces ? "runs, REPLACING its results (made with other inputs or options)"
                              : "runs");
        break;
      case StagePlan::Action::kNotRun:
        out << "not run (not asked for)";
        break;
    }
    out << "\n";
  }
  return out.str();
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
  PipelineOptions options;
  for (const QString& s : stages) options.only.push_back(s.toStdString());
  Launch(dataset.toStdString(), project.toStdString(), std::move(options), config);
}

void StageRunner::Start(const RunPreview& preview) {
  Launch(preview.dataset.string(), preview.project.string(), preview.options, preview.config);
}

void StageRunner::Launch(const std::string& dataset_path, const std::string& project_path,
                         PipelineOptions options, PipelineConfig config) {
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
