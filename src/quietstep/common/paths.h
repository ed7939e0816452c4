#pragma once
// Where the shipped model and config files are found.
#include <string>

namespace quietstep {

// Root of the quietstep checkout (QUIETSTEP_ROOT in the environment overrides the
// compiled-in source directory).
std::string projectRoot();
// projectRoot() + "/" + relative, unless `relative` is already absolute.
std::string projectPath(const std::string& relative);

}  // namespace quietstep
