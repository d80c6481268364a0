#pragma once
// The report's sections, one builder per stage (ui/workspace/report.h), and the small helpers
// they share. Internal to report*.cc.

#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "io/project.h"
#include "ui/workspace/report.h"

namespace semap::ui::report {

/// The charts' colours: the first and second series (e.g. unary and after the CRF), the ground
/// truth, and marks of what went wrong.
inline constexpr Rgb kFirstColor{31, 119, 180};
inline constexpr Rgb kSecondColor{255, 127, 14};
inline constexpr Rgb kTruthColor{90, 90, 90};
inline constexpr Rgb kLightColor{190, 190, 190};
inline constexpr Rgb kWrongColor{214, 39, 40};

/// `value` with `digits` decimals and its unit ("97.6 %", "0.027 m", "12").
std::string Fixed(double value, int digits, const std::string& unit);

/// A figure of a stage's summary shown as a fact, when the summary has it.
struct Fact {
  const char* key;
  const char* name;
  int digits;
  const char* unit;
};
void AddFacts(Section& section, const nlohmann::json& summary, std::initializer_list<Fact> facts);

/// A bar per band of eval/mesh_metrics.h ShareByBand's JSON (empty bands left out); nullopt
/// when every band is empty.
std::optional<Chart> BandChart(const nlohmann::json& bands, const std::string& id,
                               const std::string& title, const std::string& series);

Section DepthSection(const SceneModel& model, const Project& project,
                     const std::filesystem::path& out_dir, const ReportOptions& options,
                     Progress& progress);
Section FusionSection(const Project& project);
Section OctreeSection(const Project& project);
Section Semantic3dSection(const SceneModel& model, const Project& project);
Section ExportSection(const Project& project);
Section GroundMapSection(const SceneModel& model, const Project& project,
                         const std::filesystem::path& out_dir, const ReportOptions& options);

Section LabelsSection(const SceneModel& model, const Project& project,
                      const ReportOptions& options);
Section RecursiveSection(const Project& project);
Section AnnotationSection(const SceneModel& model, const Project& project);

}  // namespace semap::ui::report
