#include "quietstep/common/paths.h"

#include <cstdlib>

namespace quietstep {

std::string projectRoot() {
  if (const char* env = std::getenv("QUIETSTEP_ROOT"); env != nullptr && env[0] != '\0') return env;
  return QUIETSTEP_SOURCE_DIR;
}

std::string projectPath(const std::string& relative) {
  if (!relative.empty() && relative[0] == '/') return relative;
  return projectRoot() + "/" + relative;
}

}  // namespace quietstep
