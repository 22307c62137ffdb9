#pragma once
// What a binary says to --version (issue 29): its name, pam-ilc's version (CMakeLists.txt's
// project()), the commit it was built from and that commit's date.
#include <string>

namespace pam::util {

// "pam-plant (pam-ilc 0.1.0, commit 6abb7f3c0d1e of 2026-12-21)"
std::string version_text(const std::string& program);

}  // namespace pam::util
