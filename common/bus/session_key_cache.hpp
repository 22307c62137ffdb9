// Fast DDS 2.9.1 derives a session key (an HMAC-SHA256 through OpenSSL, 5.7 us on the 2-core CI VM,
// and a take of OpenSSL's global lock) for every secured submessage it receives, twice with origin
// authentication, although a writer keeps one session for 32 messages: on the per-sample topics that
// is four derivations per plant -> controller -> plant hop. session_key_cache.cpp interposes the
// derivation (the executable's definition wins over the library's, whose calls go through its PLT)
// and remembers the last ones per thread: the same key, from the library's own function on a miss,
// without the HMAC on a hit. Linked into every program that links pam_dds (dds_context.cpp reads the
// counters, which pulls the file into the link). tests/bench/security_cost.sh measures what it saves.
#pragma once

#include <cstdint>

namespace pam::bus {

struct SessionKeyMemoStats {
  std::uint64_t hits = 0, misses = 0;  // this process's derivations found / made, all threads
  bool library_found = false;          // libfastrtps's own derivation, for the misses
};
SessionKeyMemoStats session_key_memo_stats() noexcept;

}  // namespace pam::bus
