// The session key memo (common/bus/session_key_cache.hpp) against libfastrtps's own derivation: the
// same 32 bytes for every input, from the memo as from the library, and a different key for every
// input that differs in one part. No participant: the derivation is called directly.
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <random>

#include "bus/session_key_cache.hpp"

namespace {

using Key = std::array<std::uint8_t, 32>;
using Derive = void (*)(void*, Key&, bool, const Key&, const Key&, std::uint32_t, int);
constexpr const char* kSymbol =
    "_ZN8eprosima8fastrtps4rtps8security20AESGCMGMAC_Transform18compute_sessionkeyERSt5arrayIhLm32EEbRKS5_S8_ji";

// What libfastrtps's PLT calls reach (the first definition in the global scope: this program's, the
// memo), and the library's own, after it.
Derive global_definition() { return reinterpret_cast<Derive>(::dlsym(RTLD_DEFAULT, kSymbol)); }
Derive library_definition() { return reinterpret_cast<Derive>(::dlsym(RTLD_NEXT, kSymbol)); }

struct Input {
  bool receiver_specific = false;
  Key master_key{}, master_salt{};
  std::uint32_t session_id = 0;
  int key_len = 32;
};

Key derive(Derive f, const Input& in) {
  Key out{};
  out.fill(0xAA);
  f(nullptr, out, in.receiver_specific, in.master_key, in.master_salt, in.session_id, in.key_len);
  return out;
}

Input random_input(std::mt19937_64& rng) {
  Input in;
  for (auto& b : in.master_key) b = static_cast<std::uint8_t>(rng());
  for (auto& b : in.master_salt) b = static_cast<std::uint8_t>(rng());
  in.session_id = static_cast<std::uint32_t>(rng());
  in.receiver_specific = (rng() & 1) != 0;
  in.key_len = (rng() & 1) ? 32 : 16;
  return in;
}

TEST(SessionKeyMemo, IsWhatTheLibraryCalls) {
  // The executable's definition comes first, so the library's calls (through its PLT) reach the memo.
  const Derive memo = global_definition(), library = library_definition();
  ASSERT_NE(memo, nullptr);
  ASSERT_NE(library, nullptr) << "libfastrtps is not loaded in this test";
  EXPECT_NE(reinterpret_cast<void*>(memo), reinterpret_cast<void*>(library));
  EXPECT_TRUE(pam::bus::session_key_memo_stats().library_found);
}

TEST(SessionKeyMemo, SameKeysAsTheLibraryOnMissAndHit) {
  const Derive memo = global_definition(), library = library_definition();
  ASSERT_TRUE(memo && library);
  std::mt19937_64 rng(7);
  for (int i = 0; i < 300; ++i) {
    const Input in = random_input(rng);
    const Key expected = derive(library, in);
    const auto before = pam::bus::session_key_memo_stats();
    EXPECT_EQ(derive(memo, in), expected) << "miss, input " << i;
    EXPECT_EQ(derive(memo, in), expected) << "hit, input " << i;
    const auto after = pam::bus::session_key_memo_stats();
    EXPECT_EQ(after.misses - before.misses, 1u) << "input " << i;
    EXPECT_EQ(after.hits - before.hits, 1u) << "input " << i;
  }
}

TEST(SessionKeyMemo, EveryPartOfTheInputCounts) {
  // One input remembered, then each part changed alone: the memo must not answer with the
  // remembered key, but with the library's for the changed input.
  const Derive memo = global_definition(), library = library_definition();
  ASSERT_TRUE(memo && library);
  std::mt19937_64 rng(11);
  Input base = random_input(rng);
  base.key_len = 32;
  const Key remembered = derive(memo, base);
  auto changed = [&](const char* what, Input in) {
    const Key k = derive(memo, in);
    EXPECT_NE(k, remembered) << what;
    EXPECT_EQ(k, derive(library, in)) << what;
  };
  Input in = base;
  in.master_key[31] ^= 1;  // the last byte: a key of 32 bytes is used whole
  changed("master key", in);
  in = base;
  in.master_salt[0] ^= 1;
  changed("salt", in);
  in = base;
  in.session_id += 1;
  changed("session id", in);
  in = base;
  in.receiver_specific = !in.receiver_specific;
  changed("receiver specific", in);
  in = base;
  in.key_len = 16;
  changed("key length", in);
  EXPECT_EQ(derive(memo, base), remembered);
}

TEST(SessionKeyMemo, ManyKeysInTurn) {
  // More keys than the memo keeps, cycled: every answer still the library's.
  const Derive memo = global_definition(), library = library_definition();
  ASSERT_TRUE(memo && library);
  std::mt19937_64 rng(13);
  std::vector<Input> inputs;
  for (int i = 0; i < 40; ++i) inputs.push_back(random_input(rng));
  for (int round = 0; round < 3; ++round)
    for (std::size_t i = 0; i < inputs.size(); ++i)
      EXPECT_EQ(derive(memo, inputs[i]), derive(library, inputs[i])) << "round " << round << " input " << i;
}

}  // namespace
