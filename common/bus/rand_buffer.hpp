// Fast DDS 2.9.1 draws a fresh 8-byte IV suffix for every payload it encrypts, with OpenSSL's
// RAND_bytes (AESGCMGMAC_Transform::encode_serialized_payload): on OpenSSL 3 each call takes the
// thread's DRBG, a getpid() system call for its fork check and a CTR-DRBG generate, 1.75 us in a tight
// loop on the 2-core CI VM and about 4 us on the real-time loop (perf of pam-plant at 1 ms: half of
// its encode time), once per sample on each side of the secured hop. rand_buffer.cpp interposes
// RAND_bytes (the executable's definition wins over libcrypto's for libfastrtps's calls through its
// PLT) and serves small requests (up to 64 bytes) from a per-thread buffer of 4,096 bytes filled by
// libcrypto's own RAND_bytes: the same generator's output, fetched 512 IVs at a time. Every byte is
// served once and wiped as it goes out; a fork empties the buffers (pthread_atfork), so a child never
// repeats its parent's bytes; larger requests, and all with PAM_DDS_RAND_BUFFER=0, go to libcrypto.
// Linked into every program that links pam_dds (dds_context.cpp reads the counters).
#pragma once

#include <cstdint>

namespace pam::bus {

struct RandBufferStats {
  std::uint64_t served = 0;    // requests served from a buffer, all threads
  std::uint64_t fills = 0;     // buffers filled by libcrypto
  std::uint64_t passed = 0;    // requests passed to libcrypto as they came (large, or the buffer off)
  bool library_found = false;  // libcrypto's own RAND_bytes
};
RandBufferStats rand_buffer_stats() noexcept;

namespace rand_buffer {
// What PAM_DDS_RAND_BUFFER's value means: off for "0", on otherwise (unset too).
bool enabled_by(const char* value) noexcept;
}  // namespace rand_buffer

}  // namespace pam::bus
