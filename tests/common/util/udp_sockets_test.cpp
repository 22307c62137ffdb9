// common/util/udp_sockets.hpp against sockets this test binds itself on 127.0.0.1 (no datagram sent).
#include "util/udp_sockets.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>

namespace pam::util {
namespace {

struct Bound {
  int fd = -1;
  int port = 0;
  Bound() {
    fd = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;  // any free port
    EXPECT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    socklen_t n = sizeof a;
    EXPECT_EQ(getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n), 0);
    port = ntohs(a.sin_port);
  }
  ~Bound() { close(fd); }
};

bool has(const std::vector<UdpSocket>& v, int port) {
  return std::any_of(v.begin(), v.end(),
                     [&](const UdpSocket& s) { return s.port == port && s.address == htonl(INADDR_LOOPBACK); });
}

TEST(UdpSockets, FindsTheSocketsThisProcessBoundWithAddressAndPort) {
  Bound a, b;
  auto mine = udp_sockets_of("self");
  ASSERT_TRUE(mine.has_value());
  EXPECT_TRUE(has(*mine, a.port));
  EXPECT_TRUE(has(*mine, b.port));
  // By pid too, the same sockets.
  auto by_pid = udp_sockets_of(std::to_string(getpid()));
  ASSERT_TRUE(by_pid.has_value());
  EXPECT_TRUE(has(*by_pid, a.port));
}

TEST(UdpSockets, ASocketClosedIsNoLongerListedAndNoProcessGivesNothing) {
  int port = 0;
  {
    Bound c;
    port = c.port;
    EXPECT_TRUE(has(*udp_sockets_of("self"), port));
  }
  const auto after = udp_sockets_of("self");
  if (after) {
    EXPECT_FALSE(has(*after, port));
  }
  EXPECT_FALSE(udp_sockets_of("999999999").has_value());  // no such process
}

}  // namespace
}  // namespace pam::util
