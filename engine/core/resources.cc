#include "core/resources.h"

#include <cstdlib>

namespace semap {

std::filesystem::path ResourceDir() {
  if (const char* dir = std::getenv("SEMAP_RESOURCE_DIR"); dir != nullptr && *dir != '\0') {
    return dir;
  }
  return SEMAP_SOURCE_RESOURCE_DIR;
}

}  // namespace semap
