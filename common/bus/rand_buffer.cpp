// A per-thread buffer in front of OpenSSL's RAND_bytes for the secured payloads' IVs (see
// rand_buffer.hpp for why and how).
#include "bus/rand_buffer.hpp"

#include <dlfcn.h>
#include <openssl/crypto.h>
#include <pthread.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace pam::bus::rand_buffer {
namespace {

using RandBytes = int (*)(unsigned char* buf, int num);

constexpr int kSize = 4096;    // one libcrypto call per 512 IVs of 8 bytes
constexpr int kServeMax = 64;  // larger requests (keys, handshake nonces) go to libcrypto as they come

std::atomic<std::uint64_t> g_served{0}, g_fills{0}, g_passed{0};
// Bumped in a forked child: every buffer filled before it is stale there.
std::atomic<std::uint64_t> g_generation{1};

RandBytes library_rand() {
  static RandBytes fn = [] { return reinterpret_cast<RandBytes>(::dlsym(RTLD_NEXT, "RAND_bytes")); }();
  return fn;
}

bool buffer_on() {
  static const bool on = enabled_by(std::getenv("PAM_DDS_RAND_BUFFER"));
  return on;
}

void wipe(unsigned char* p, std::size_t n) { OPENSSL_cleanse(p, n); }  // libcrypto's, never elided

struct Buffer {
  unsigned char data[kSize];
  int pos = kSize;               // the next byte to serve; kSize = empty
  std::uint64_t generation = 0;  // g_generation when filled
  ~Buffer() { wipe(data, sizeof data); }
};
thread_local Buffer t_buffer;

void on_fork_child() { g_generation.fetch_add(1, std::memory_order_acq_rel); }
// Registered when the program starts (the file is linked wherever pam_dds is: dds_context.cpp reads
// the counters), before any thread of Fast DDS exists.
const int g_registered = ::pthread_atfork(nullptr, nullptr, on_fork_child);

RandBytes library_or_die() {
  RandBytes real = library_rand();
  if (real == nullptr) {  // libcrypto is linked into every program with this file: never
    std::fputs("pam: libcrypto's RAND_bytes not found (common/bus/rand_buffer.cpp)\n", stderr);
    std::abort();
  }
  return real;
}

}  // namespace

bool enabled_by(const char* value) noexcept { return !(value && std::strcmp(value, "0") == 0); }

}  // namespace pam::bus::rand_buffer

// The interposed function, of libcrypto's signature (openssl/rand.h: int RAND_bytes(unsigned char*, int)):
// 1 with num bytes written, as libcrypto's; 0 when the generator fails (nothing served then).
extern "C" int RAND_bytes(unsigned char* buf, int num) {
  using namespace pam::bus::rand_buffer;
  RandBytes real = library_or_die();
  if (num <= 0 || num > kServeMax || !buffer_on()) {
    g_passed.fetch_add(1, std::memory_order_relaxed);
    return real(buf, num);
  }
  Buffer& b = t_buffer;
  const std::uint64_t generation = g_generation.load(std::memory_order_acquire);
  if (b.generation != generation) {  // filled before a fork: the parent may serve these same bytes
    wipe(b.data, sizeof b.data);
    b.pos = kSize;
    b.generation = generation;
  }
  if (kSize - b.pos < num) {
    wipe(b.data + b.pos, static_cast<std::size_t>(kSize - b.pos));
    b.pos = kSize;
    if (real(b.data, kSize) != 1) {
      wipe(b.data, sizeof b.data);
      return 0;
    }
    b.pos = 0;
    g_fills.fetch_add(1, std::memory_order_relaxed);
  }
  std::memcpy(buf, b.data + b.pos, static_cast<std::size_t>(num));
  wipe(b.data + b.pos, static_cast<std::size_t>(num));
  b.pos += num;
  g_served.fetch_add(1, std::memory_order_relaxed);
  return 1;
}

namespace pam::bus {

RandBufferStats rand_buffer_stats() noexcept {
  using namespace rand_buffer;
  (void)g_registered;
  return {g_served.load(std::memory_order_relaxed), g_fills.load(std::memory_order_relaxed),
          g_passed.load(std::memory_order_relaxed), library_rand() != nullptr};
}

}  // namespace pam::bus
