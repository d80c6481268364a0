#pragma once

#include "pipeline/stage.h"

namespace semap {

/// Reads every frame once (images, and ground truth where present) so that unreadable,
/// truncated or mis-sized frames are found before any heavy stage runs. Bad frames are listed in
/// check/bad_frames.json and skipped by later stages; the run fails only when no frame is usable.
class CheckStage : public Stage {
 public:
  std::string name() const override { return stage_names::kCheck; }
  std::string description() const override { return "read and validate every frame"; }
  nlohmann::json options() const override { return nlohmann::json::object(); }
  StageRecord Run(StageContext& context) override;
  /// The union of the segments' bad frames, renumbered.
  bool mergeable() const override { return true; }
  StageRecord Merge(StageContext& context) override;

 private:
  /// Writes check/bad_frames.json; throws semap::Error when every frame is bad.
  StageRecord Record(StageContext& context, const nlohmann::json& bad) const;
};

/// Indices of the frames the check stage found unusable (empty when it has not run).
std::vector<int> BadFrames(const Project& project);

}  // namespace semap
