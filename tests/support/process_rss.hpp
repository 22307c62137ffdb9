// This process's resident memory (VmRSS of /proc/self/status) in MiB, 0 when unreadable: for the
// store's footprint test and bench, which check that memory stays flat over many commits.
#pragma once

#include <fstream>
#include <string>

namespace pam::test {

inline double rss_mb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0.0;
}

}  // namespace pam::test
