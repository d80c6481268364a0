#include <cstdio>
#include <filesystem>

#include "cli_options.h"
#include "commands.h"
#include "core/error.h"
#include "io/dataset.h"
#include "io/image_io.h"
#include "synth/objects.h"
#include "synth/sequence.h"
#include "terminal_progress.h"

namespace semap::app {

void AddSynthCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "synth",
      "Generate a synthetic street: stereo images with exact ground truth (labels, "
      "instances, depth, poses, world mesh) in the KITTI layout");
  auto options = std::make_shared<SynthOptions>();
  auto out = std::make_shared<std::string>();
  AddSynthOptions(*cmd, *options);
  cmd->add_option("--out", *out, "output folder")->required();
  cmd->callback([options, out] {
    options->Check();
    TerminalProgress progress;
    const SynthSummary summary = WriteSynthSequence(*options, *out, progress);
    std::printf("%s\n", summary.BriefReport().c_str());
  });
}

namespace {

// The instances a scene edit can name: id, kind, centre and size in the world, and the frames
// whose ground truth sees them.
void ListInstances(const std::filesystem::path& dir, bool any_class) {
  const SynthOptions options = SynthOptions::OfSequence(dir);
  const SynthSequence sequence(options);
  const synth::World& world = sequence.world();
  const Dataset dataset = Dataset::Open(dir);
  const LabelSet labels = LabelSet::Load("road13");
  struct Seen {
    int frames = 0, first = -1, last = -1, most = 0;
  };
  std::vector<Seen> seen(world.instances.size() + 1);
  for (int i = 0; i < dataset.size(); ++i) {
    const auto& file = dataset.frames()[i].gt_instances;
    if (!file) continue;
    const cv::Mat ids = ReadImage(*file);
    if (ids.type() != CV_16UC1) throw Error(*file, "is not a 16-bit instance image");
    std::vector<int> count(seen.size(), 0);
    for (int v = 0; v < ids.rows; ++v) {
      const auto* row = ids.ptr<uint16_t>(v);
      for (int u = 0; u < ids.cols; ++u) {
        if (row[u] < count.size()) ++count[row[u]];
      }
    }
    for (size_t id = 1; id < count.size(); ++id) {
      if (count[id] == 0) continue;
      Seen& s = seen[id];
      s.frames += 1, s.last = i, s.most = std::max(s.most, count[id]);
      if (s.first < 0) s.first = i;
    }
  }
  std::printf("%6s  %-14s %-15s %27s  %16s  %s\n", "id", "kind", "class", "centre x y z (m)",
              "size x y z (m)", "frames seen (most pixels)");
  const synth::ClassIds ids = synth::ClassIds::FromLabelSet(labels);
  for (const synth::InstanceBox& box : synth::InstanceBoxes(world)) {
    const synth::InstanceInfo& info = world.instances[box.id - 1];
    if (!any_class && info.label != ids.vehicle) continue;
    const Eigen::Vector3d c = (box.lo + box.hi) / 2, size = box.hi - box.lo;
    const Seen& s = seen[box.id];
    std::printf("%6u  %-14s %-15s %9.2f %8.2f %8.2f  %5.2f %5.2f %5.2f  ", box.id,
                info.kind.c_str(), labels.at(info.label).name.c_str(), c.x(), c.y(), c.z(),
                size.x(), size.y(), size.z());
    if (s.frames == 0) {
      std::printf("none\n");
    } else {
      std::printf("%d: %d-%d (%d)\n", s.frames, s.first, s.last, s.most);
    }
  }
  for (const synth::MovingVehicle& v : world.moving_vehicles) {
    std::printf("%6u  %-14s %-15s moving (delete only)\n", v.instance, "moving_car", "vehicle");
  }
}

}  // namespace

void AddEditSceneCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "edit-scene",
      "Edit a synthetic street (move, rotate, delete, duplicate its vehicles, insert new ones: "
      "docs/scene-editing.md) and re-render it with exact ground truth: images, labels, "
      "instances, depth and the world mesh; the edits are recorded in the new synth.json, so the "
      "same edits give byte-identical output");
  struct Args {
    std::string dataset, edits, out;
    synth::SceneEditOptions options;
    bool list = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("DATASET", args->dataset, "synthetic dataset of `semap synth`")->required();
  cmd->add_option("--edits", args->edits, "edit list (semap-scene-edits JSON)");
  cmd->add_option("--out", args->out, "folder for the edited dataset");
  cmd->add_flag("--list", args->list,
                "list the vehicles (with --any-class every instance) with their centre, size "
                "and the frames that see them, instead of editing");
  cmd->add_flag("--any-class", args->options.any_class,
                "edit instances of any class (buildings, trees...), not only vehicles");
  cmd->add_flag("--strict", args->options.strict, "an overlap between objects is an error");
  cmd->callback([args] {
    namespace fs = std::filesystem;
    const fs::path in = args->dataset, out = args->out;
    if (args->list) {
      ListInstances(in, args->options.any_class);
      return;
    }
    if (args->edits.empty() || args->out.empty()) {
      throw CLI::ValidationError("edit-scene", "--edits and --out are required (or --list)");
    }
    std::error_code ec;
    if (fs::exists(out) && fs::equivalent(in, out, ec)) {
      throw Error(out, "is the dataset being edited; write the edited one elsewhere");
    }
    SynthOptions options = SynthOptions::OfSequence(in);
    const SceneEdits edits = SceneEdits::Load(args->edits);
    // Checked on the world before anything is written.
    const synth::SceneEditReport report = CheckSceneEdits(options, edits, args->options);
    for (const std::string& warning : report.warnings) {
      std::fprintf(stderr, "warning: %s\n", warning.c_str());
    }
    for (size_t i = 0; i < report.new_instances.size(); ++i) {
      if (report.new_instances[i] > 0) {
        std::printf("edit %zu: new instance %u\n", i, report.new_instances[i]);
      }
    }
    options.edits.edits.insert(options.edits.edits.end(), edits.edits.begin(), edits.edits.end());
    TerminalProgress progress;
    const SynthSummary summary = WriteSynthSequence(options, out, progress);
    std::printf("%zu edits; %s\n", edits.edits.size(), summary.BriefReport().c_str());
  });
}

}  // namespace semap::app
