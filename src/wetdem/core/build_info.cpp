#include "wetdem/core/build_info.hpp"

#include "wetdem_build_info.hpp"  // generated at build time by cmake/build_info.cmake

namespace wetdem {

const char* build_version() {
  return WETDEM_BUILD_VERSION;
}

const char* build_commit() {
  return WETDEM_BUILD_COMMIT;
}

std::string build_description() {
  return std::string(build_version()) + " (commit " + build_commit() + ")";
}

}  // namespace wetdem
