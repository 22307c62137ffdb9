// The main loop's heartbeat: READY=1 and WATCHDOG=1 reach a fake systemd (a datagram socket named
// by NOTIFY_SOCKET, as systemd sets it for a unit with WatchdogSec=), and the heartbeat file pamctl
// watches is touched, at most once per period.
#include "services/common/liveness.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

namespace pam::services {
namespace {

namespace fs = std::filesystem;

class FakeSystemd {
 public:
  explicit FakeSystemd(const std::string& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    if (path.size() >= sizeof a.sun_path) return;  // a socket path is at most 107 bytes
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    ::unlink(path.c_str());
    bound_ = ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    timeval tv{1, 0};  // a receive waits at most 1 s
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~FakeSystemd() {
    ::close(fd_);
    ::unlink(path_.c_str());
  }
  bool bound() const { return bound_; }
  // The next notification, or "" after 1 s.
  std::string next() {
    char buf[256];
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool bound_ = false;
};

double mtime(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return -1.0;
  return static_cast<double>(st.st_mtim.tv_sec) + 1e-9 * static_cast<double>(st.st_mtim.tv_nsec);
}

class LivenessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(PAM_TEST_DATA_DIR) /
           ("liveness_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    ::unsetenv("NOTIFY_SOCKET");
    ::unsetenv("WATCHDOG_USEC");
    ::unsetenv("WATCHDOG_PID");
    fs::remove_all(dir_);
  }
  fs::path dir_;
};

TEST_F(LivenessTest, ReadyAndWatchdogReachSystemdAndTheHeartbeatFileIsTouched) {
  // The socket lives in a short directory of its own: a checkout's build path can make
  // dir_/notify longer than the 107 bytes a socket's name may have (CI's did).
  char tmpl[] = "/tmp/pam-notify-XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  const std::string sock = std::string(tmpl) + "/notify";
  struct Cleanup {
    std::string d;
    ~Cleanup() { fs::remove_all(d); }
  } cleanup{tmpl};
  FakeSystemd systemd(sock);
  ASSERT_TRUE(systemd.bound()) << sock;
  ::setenv("NOTIFY_SOCKET", sock.c_str(), 1);
  ::setenv("WATCHDOG_USEC", "200000", 1);  // WatchdogSec=0.2: a beat every 0.1 s at most
  ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  const std::string file = (dir_ / "plant.alive").string();
  Liveness l(file);
  EXPECT_EQ(l.watchdog_usec(), 200000u);
  l.ready();
  EXPECT_EQ(systemd.next(), "READY=1");
  EXPECT_EQ(systemd.next(), "WATCHDOG=1");  // ready() is the first beat
  const double first = mtime(file);
  ASSERT_GT(first, 0.0);
  l.beat();  // too soon: nothing
  std::this_thread::sleep_for(std::chrono::milliseconds(120));
  l.beat();
  EXPECT_EQ(systemd.next(), "WATCHDOG=1");
  EXPECT_GT(mtime(file), first);
  EXPECT_TRUE(l.last_error().empty()) << l.last_error();
}

TEST_F(LivenessTest, WithoutSystemdOnlyTheFileOnceASecond) {
  const std::string file = (dir_ / "memory.alive").string();
  Liveness l(file);
  EXPECT_EQ(l.watchdog_usec(), 0u);
  l.ready();
  const double first = mtime(file);
  ASSERT_GT(first, 0.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  l.beat();
  EXPECT_EQ(mtime(file), first);  // within the second: not touched again
}

TEST_F(LivenessTest, AHeartbeatFileThatCannotBeWrittenIsAnErrorNotACrash) {
  Liveness l((dir_ / "no-such-dir" / "x.alive").string());
  l.ready();
  EXPECT_NE(l.last_error().find("cannot write"), std::string::npos) << l.last_error();
}

}  // namespace
}  // namespace pam::services
