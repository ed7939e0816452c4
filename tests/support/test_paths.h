#pragma once
// Paths of the shipped model files, for tests.
#include <string>

namespace quietstep::test {

inline std::string go1Model() { return std::string(QUIETSTEP_SOURCE_DIR) + "/models/go1/go1.xml"; }
inline std::string flatScene() { return std::string(QUIETSTEP_SOURCE_DIR) + "/models/go1/scenes/flat.xml"; }

}  // namespace quietstep::test
