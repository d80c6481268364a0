#pragma once
// Labelling a plain folder of images (no calibration, no poses, e.g. CamVid): `semap label
// IMAGES` and `semap crf IMAGES --scores DIR`. Outputs follow io/frame_labels.h's layout
// (index/, color/, scores/ per image stem). Images run in parallel, one per thread.

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/label_set.h"
#include "core/progress.h"
#include "segmentation/image_crf.h"
#include "segmentation/label_sequence.h"
#include "segmentation/segmentation_model.h"

namespace semap {

/// Classifies the images of `images` (options.first_frame/end_frame select by sorted position)
/// with `model` and the options' CRF into `out` (index/, color/, scores/). Returns {"images",
/// "classify_ms_per_image", "crf_ms_per_image"}. Throws semap::Error for a depth model (a plain
/// folder has no 3D cues), an empty selection or an unreadable image; semap::Cancelled.
nlohmann::json LabelImageFolder(const SegmentationModel& model, const std::filesystem::path& images,
                                const LabelSequenceOptions& options,
                                const std::filesystem::path& out, Progress& progress);

/// The image CRF over external class scores: IMAGES/<stem>.png with SCORES/<stem>.npz (or .npy,
/// io/class_scores.h) into OUT/index/<stem>.png and OUT/color/<stem>.png, and OUT/crf.json with
/// every image's energies and times. Returns that summary. Throws semap::Error naming an image
/// without scores, scores of another size or label count; semap::Cancelled.
nlohmann::json CrfImageFolder(const std::filesystem::path& images,
                              const std::filesystem::path& scores, const LabelSet& labels,
                              const ImageCrfOptions& options, const std::filesystem::path& out,
                              Progress& progress);

}  // namespace semap
