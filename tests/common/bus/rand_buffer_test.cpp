// The RAND_bytes buffer (common/bus/rand_buffer.hpp): it is what libcrypto's callers reach, every
// request gets bytes no other request got (across refills too), a forked child never repeats the
// bytes its parent serves next, large requests go to libcrypto, and PAM_DDS_RAND_BUFFER=0 means off.
// No participant.
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <openssl/rand.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <set>

#include "bus/rand_buffer.hpp"

namespace {

using Eight = std::array<unsigned char, 8>;

Eight draw() {
  Eight e{};
  EXPECT_EQ(RAND_bytes(e.data(), static_cast<int>(e.size())), 1);
  return e;
}

TEST(RandBuffer, IsWhatLibcryptosCallersReach) {
  void* global = ::dlsym(RTLD_DEFAULT, "RAND_bytes");
  void* library = ::dlsym(RTLD_NEXT, "RAND_bytes");
  ASSERT_NE(global, nullptr);
  ASSERT_NE(library, nullptr) << "libcrypto's RAND_bytes is not behind this program's";
  EXPECT_NE(global, library) << "the buffer is not interposed: libfastrtps would call libcrypto's";
  EXPECT_TRUE(pam::bus::rand_buffer_stats().library_found);
}

TEST(RandBuffer, EveryRequestGetsItsOwnBytesAcrossRefills) {
  const auto before = pam::bus::rand_buffer_stats();
  std::set<Eight> seen;
  const int n = 2000;  // 16,000 bytes: four buffers
  for (int i = 0; i < n; ++i) seen.insert(draw());
  EXPECT_EQ(seen.size(), static_cast<std::size_t>(n)) << "a repeated IV";
  const auto after = pam::bus::rand_buffer_stats();
  EXPECT_EQ(after.served - before.served, static_cast<std::uint64_t>(n));
  EXPECT_GE(after.fills - before.fills, 3u);
  EXPECT_LE(after.fills - before.fills, 5u);
  // Odd sizes, up to the largest served, straddle the buffer's end and still never repeat.
  std::set<std::array<unsigned char, 64>> big;
  for (int i = 0; i < 200; ++i) {
    std::array<unsigned char, 64> b{};
    ASSERT_EQ(RAND_bytes(b.data(), 13 + i % 52), 1);
    big.insert(b);
  }
  EXPECT_EQ(big.size(), 200u);
}

TEST(RandBuffer, LargeRequestsGoToLibcrypto) {
  const auto before = pam::bus::rand_buffer_stats();
  std::array<unsigned char, 65> a{}, b{};
  ASSERT_EQ(RAND_bytes(a.data(), 65), 1);
  ASSERT_EQ(RAND_bytes(b.data(), 65), 1);
  EXPECT_NE(std::memcmp(a.data(), b.data(), a.size()), 0);
  const auto after = pam::bus::rand_buffer_stats();
  EXPECT_EQ(after.passed - before.passed, 2u);
  EXPECT_EQ(after.served, before.served);
}

TEST(RandBuffer, AForkedChildDoesNotRepeatWhatItsParentServesNext) {
  draw();  // the buffer holds bytes now, most of 4,096
  int fd[2];
  ASSERT_EQ(::pipe(fd), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    Eight e{};
    const int ok = RAND_bytes(e.data(), 8);
    const bool written = ::write(fd[1], e.data(), e.size()) == static_cast<ssize_t>(e.size());
    ::_exit(ok == 1 && written ? 0 : 1);
  }
  ::close(fd[1]);
  Eight from_child{};
  ASSERT_EQ(::read(fd[0], from_child.data(), from_child.size()), static_cast<ssize_t>(from_child.size()));
  ::close(fd[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const Eight next = draw();  // what the parent's buffer serves next: the child must not have had it
  EXPECT_NE(from_child, next) << "the child served its parent's next bytes";
}

TEST(RandBuffer, OnlyZeroTurnsItOff) {
  EXPECT_TRUE(pam::bus::rand_buffer::enabled_by(nullptr));
  EXPECT_TRUE(pam::bus::rand_buffer::enabled_by("1"));
  EXPECT_TRUE(pam::bus::rand_buffer::enabled_by(""));
  EXPECT_FALSE(pam::bus::rand_buffer::enabled_by("0"));
}

}  // namespace
