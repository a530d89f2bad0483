// The build's provenance: wetdem's version (CMake's project version) and the commit of the source
// tree it was built from, written into every run's log, run.json and summary.json, so that a
// result names the code that made it (`wetdem --version` prints both).
#pragma once

#include <string>

namespace wetdem {

// "0.1.0"
const char* build_version();
// the commit of the source tree at build time, 12 hex digits (`git describe --always --dirty
// --abbrev=12 --exclude=*`), with "-dirty" for uncommitted changes; "unknown" for a build outside
// a git checkout
const char* build_commit();
// "0.1.0 (commit 839344c9a1b2)"
std::string build_description();

}  // namespace wetdem
