// A memo of Fast DDS 2.9.1's session key derivation (see session_key_cache.hpp for why and how).
//
// AESGCMGMAC_Transform::compute_sessionkey(session_key, receiver_specific, master_key, master_salt,
// session_id, key_len) is HMAC-SHA256(master_key, "SessionKey" or "SessionReceiverKey" | salt |
// session_id): a pure function of its arguments, which never reads the object it is called on.
// libfastrtps calls it through its PLT (13 call sites), so this definition, exported by the
// executable that links pam_dds, is the one they reach; a miss calls the library's own, found with
// dlsym(RTLD_NEXT), so every key is the library's, byte for byte.
#include "bus/session_key_cache.hpp"

#include <dlfcn.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace pam::bus::session_key_memo {
namespace {

using Key = std::array<std::uint8_t, 32>;
// The member function's ABI: `this` first, then the arguments as declared.
using Derive = void (*)(void* self, Key& session_key, bool receiver_specific, const Key& master_key,
                        const Key& master_salt, std::uint32_t session_id, int key_len);

constexpr const char* kSymbol =
    "_ZN8eprosima8fastrtps4rtps8security20AESGCMGMAC_Transform18compute_sessionkeyERSt5arrayIhLm32EEbRKS5_S8_ji";

std::atomic<std::uint64_t> g_hits{0}, g_misses{0};

Derive library_derive() {
  static Derive fn = [] {
    void* p = ::dlsym(RTLD_NEXT, kSymbol);
    return reinterpret_cast<Derive>(p);
  }();
  return fn;
}

// PAM_DDS_SESSION_KEY_MEMO=0 turns the memo off (every derivation the library's: the bench's
// baseline, and a way out should a Fast DDS build call this with another meaning).
bool memo_on() {
  static const bool on = [] {
    const char* v = std::getenv("PAM_DDS_SESSION_KEY_MEMO");
    return !(v && std::strcmp(v, "0") == 0);
  }();
  return on;
}

// Per thread (each Fast DDS receive thread keeps its own): the last kEntries derivations, replaced in
// turn. A session key lives for max_blocks_per_session messages of one writer (32 by default), so a
// thread that hears a few writers finds nearly every key here.
constexpr int kEntries = 16;
struct Entry {
  bool used = false;
  bool receiver_specific = false;
  int key_len = 0;
  std::uint32_t session_id = 0;
  Key master_key{}, master_salt{}, session_key{};
};
struct Memo {
  Entry e[kEntries];
  int next = 0;
  ~Memo() {
    // The keys do not outlive the thread in its memory.
    volatile std::uint8_t* p = reinterpret_cast<volatile std::uint8_t*>(e);
    for (std::size_t i = 0; i < sizeof e; ++i) p[i] = 0;
  }
};
thread_local Memo t_memo;

bool same(const Entry& x, bool receiver_specific, const Key& master_key, const Key& master_salt,
          std::uint32_t session_id, int key_len) {
  return x.used && x.session_id == session_id && x.receiver_specific == receiver_specific && x.key_len == key_len &&
         std::memcmp(x.master_key.data(), master_key.data(), master_key.size()) == 0 &&
         std::memcmp(x.master_salt.data(), master_salt.data(), master_salt.size()) == 0;
}

}  // namespace

// The interposed member function: a function of C linkage named as its mangled symbol, of the same
// ABI (an extern "C" name is the same symbol in any namespace).
extern "C" void
_ZN8eprosima8fastrtps4rtps8security20AESGCMGMAC_Transform18compute_sessionkeyERSt5arrayIhLm32EEbRKS5_S8_ji(
    void* self, Key& session_key, bool receiver_specific, const Key& master_key, const Key& master_salt,
    std::uint32_t session_id, int key_len) {
  Memo& m = t_memo;
  const bool on = memo_on();
  if (on)
    for (const Entry& x : m.e)
      if (same(x, receiver_specific, master_key, master_salt, session_id, key_len)) {
        session_key = x.session_key;
        g_hits.fetch_add(1, std::memory_order_relaxed);
        return;
      }
  Derive derive = library_derive();
  if (derive == nullptr) {  // only libfastrtps calls this, so its own definition is there: never
    std::fputs("pam: libfastrtps's compute_sessionkey not found (common/bus/session_key_cache.cpp)\n", stderr);
    std::abort();
  }
  derive(self, session_key, receiver_specific, master_key, master_salt, session_id, key_len);
  g_misses.fetch_add(1, std::memory_order_relaxed);
  if (!on) return;
  m.e[m.next] = Entry{true, receiver_specific, key_len, session_id, master_key, master_salt, session_key};
  m.next = (m.next + 1) % kEntries;
}

}  // namespace pam::bus::session_key_memo

namespace pam::bus {

SessionKeyMemoStats session_key_memo_stats() noexcept {
  using namespace session_key_memo;
  return {g_hits.load(std::memory_order_relaxed), g_misses.load(std::memory_order_relaxed),
          library_derive() != nullptr};
}

}  // namespace pam::bus
