// The UDP sockets a process holds, from /proc: the socket inodes of /proc/PID/fd joined with
// /proc/PID/net/udp (the sockets of that process's network namespace), each with its local IPv4
// address (network order, as in_addr.s_addr) and port. pam_dds uses it to check that a reader's own
// port is bound by this process (DdsContext), the forging test to find the plant's ports. Linux only.
#pragma once

#include <dirent.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace pam::util {

struct UdpSocket {
  std::uint32_t address = 0;  // network order (in_addr.s_addr)
  int port = 0;
};

// The inodes of the sockets among the file descriptors of `pid` (a process id, or "self"), as
// /proc/PID/fd names them ("socket:[INODE]"); empty when /proc cannot tell.
inline std::set<std::string> socket_inodes(const std::string& pid) {
  const std::string proc = "/proc/" + pid;
  std::set<std::string> inodes;
  if (DIR* d = opendir((proc + "/fd").c_str())) {
    while (dirent* e = readdir(d)) {
      char buf[128];
      const std::string link = proc + "/fd/" + e->d_name;
      const ssize_t n = readlink(link.c_str(), buf, sizeof buf - 1);
      if (n <= 0) continue;
      buf[n] = '\0';
      const std::string target(buf);
      if (target.rfind("socket:[", 0) == 0) inodes.insert(target.substr(8, target.size() - 9));
    }
    closedir(d);
  }
  return inodes;
}

// `pid`: a process id, or "self". std::nullopt when /proc cannot tell (not mounted, hidden by a
// sandbox, the process gone, no socket file descriptor readable).
inline std::optional<std::vector<UdpSocket>> udp_sockets_of(const std::string& pid) {
  const std::set<std::string> inodes = socket_inodes(pid);
  std::ifstream udp("/proc/" + pid + "/net/udp");
  if (!udp || inodes.empty()) return std::nullopt;
  std::vector<UdpSocket> out;
  std::string line;
  std::getline(udp, line);  // the header
  while (std::getline(udp, line)) {
    std::istringstream in(line);
    std::string sl, local, remote, st, queues, timer, retr, uid, timeout, inode;
    if (!(in >> sl >> local >> remote >> st >> queues >> timer >> retr >> uid >> timeout >> inode)) continue;
    const auto colon = local.find(':');
    if (colon == std::string::npos || !inodes.count(inode)) continue;
    try {
      // The kernel prints the s_addr word in hexadecimal: 0100007F for 127.0.0.1 on a little-endian host.
      out.push_back({static_cast<std::uint32_t>(std::stoul(local.substr(0, colon), nullptr, 16)),
                     static_cast<int>(std::stoul(local.substr(colon + 1), nullptr, 16))});
    } catch (const std::exception&) {
    }
  }
  return out;
}

}  // namespace pam::util
