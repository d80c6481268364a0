#pragma once

#include <filesystem>

namespace semap {

/// The folder holding label sets, default configs and colour maps: $SEMAP_RESOURCE_DIR when
/// set, else the source tree's resources/ folder this build was configured from.
std::filesystem::path ResourceDir();

}  // namespace semap
