#include <tasc/loop/version.hpp>

#include "tasc_version.hpp"  // generated at build time (version.cmake)

namespace tasc::loop {

const char* version_text() {
  return "tasc " TASC_VERSION_STRING " (git " TASC_GIT_COMMIT ")";
}

}  // namespace tasc::loop
