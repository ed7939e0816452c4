#pragma once
// What this build is: recorded in every summary.json and in the generated tables of
// docs/experiments.md, so a result names the code that produced it.
namespace quietstep {

// `git describe --always --dirty --abbrev=12` of the source tree at build time; with uncommitted
// changes "<sha>-dirty-<8 hex digits of a hash of the changes>"; "unknown" outside a git checkout.
const char* buildCommit();
// The project's version (CMakeLists.txt).
const char* buildVersion();

}  // namespace quietstep
