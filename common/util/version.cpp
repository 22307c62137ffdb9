#include "util/version.hpp"

#include "pam_version.hpp"

namespace pam::util {

std::string version_text(const std::string& program) {
  return program + " (pam-ilc " PAM_VERSION ", commit " PAM_GIT_DESCRIBE " of " PAM_GIT_DATE ")";
}

}  // namespace pam::util
