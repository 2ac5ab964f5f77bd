// The version of the code a result was made with: the project version and the git commit.
#pragma once

#include <string>

namespace mechsearch {

// the project version of CMakeLists.txt, e.g. "0.2.0"
const char* ProjectVersion();

// the git commit the library was built from, "-dirty" appended for uncommitted changes,
// "unknown" outside a git checkout; refreshed at every build
const char* GitCommit();

// "0.2.0+<commit>": what run manifests record as the code version
std::string CodeVersion();

// how this library was compiled: the compiler and its version, optimised or not, assertions on
// or off (e.g. "GCC 12.2.0, optimised, NDEBUG"); one commit built two ways can round apart
std::string BuildDescription();

}  // namespace mechsearch
