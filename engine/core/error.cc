#include "core/error.h"

#include <cstdio>
#include <cstdlib>

namespace semap::detail {

void CheckFailed(const char* condition, const char* file, int line, const std::string& message) {
  std::string text = std::string("internal check failed: ") + condition + " at " + file + ":" +
                     std::to_string(line);
  if (!message.empty()) text += ": " + message;
#ifdef SEMAP_DEBUG_CHECKS
  std::fprintf(stderr, "%s\n", text.c_str());
  std::abort();
#else
  throw InternalError(text);
#endif
}

}  // namespace semap::detail
