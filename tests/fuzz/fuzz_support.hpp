// What the harnesses share: reading typed values out of the fuzzer's bytes (clang's
// FuzzedDataProvider, with values biased towards the edges a handler must survive), a scratch
// folder, and the logs silenced (spdlog at off: the handlers log every refusal).
#pragma once

#include <fuzzer/FuzzedDataProvider.h>
#include <spdlog/spdlog.h>

#include <unistd.h>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>

namespace pam::fuzz {

// A failed property: libFuzzer reports the abort as a crash, with its input.
[[noreturn]] inline void fail(const char* what) {
  std::fprintf(stderr, "fuzz property failed: %s\n", what);
  std::abort();
}
#define PAM_FUZZ_CHECK(cond) ((cond) ? (void)0 : ::pam::fuzz::fail(#cond " (" __FILE__ ")"))

inline void quiet_logs() { spdlog::set_level(spdlog::level::off); }

// A folder of this process under $TMPDIR, removed at exit: files a core writes (run folders).
class ScratchDir {
 public:
  ScratchDir() {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base && *base ? base : "/tmp") + "/pam-fuzz-XXXXXX";
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};
inline const std::string& scratch_dir() {
  static const ScratchDir dir;
  return dir.path();
}

class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : p_(data, size) {}
  bool empty() { return p_.remaining_bytes() == 0; }
  std::size_t remaining() { return p_.remaining_bytes(); }

  template <class T>
  T integral() {
    return p_.ConsumeIntegral<T>();
  }
  template <class T>
  T in(T lo, T hi) {
    return p_.ConsumeIntegralInRange<T>(lo, hi);
  }
  bool boolean() { return p_.ConsumeBool(); }
  std::uint8_t byte() { return p_.ConsumeIntegral<std::uint8_t>(); }
  // One of n choices; 0 when the input is used up.
  unsigned pick(unsigned n) { return p_.ConsumeIntegralInRange<unsigned>(0, n - 1); }

  // Usually `usual`, sometimes near it, sometimes any value of the type.
  template <class T>
  T near(T usual) {
    switch (pick(8)) {
      case 0:
      case 1:
      case 2:
      case 3:
      case 4: return usual;
      case 5: return static_cast<T>(usual + 1);
      case 6: return static_cast<T>(usual - 1);
      default: return integral<T>();
    }
  }

  // A double: an ordinary value in [-scale, scale] mostly, else an edge (NaN, infinities, huge,
  // tiny, -0) or any bit pattern.
  double real(double scale = 10.0) {
    switch (pick(16)) {
      case 0: return std::numeric_limits<double>::quiet_NaN();
      case 1: return std::numeric_limits<double>::infinity();
      case 2: return -std::numeric_limits<double>::infinity();
      case 3: return 1e300;
      case 4: return -1e300;
      case 5: return std::numeric_limits<double>::denorm_min();
      case 6: return -0.0;
      case 7: {
        const std::uint64_t bits = integral<std::uint64_t>();
        double d;
        std::memcpy(&d, &bits, sizeof d);
        return d;
      }
      default: return p_.ConsumeFloatingPointInRange<double>(-scale, scale);
    }
  }
  // `usual` most of the time, else real().
  double real_near(double usual, double scale = 10.0) { return pick(4) == 3 ? real(scale) : usual; }

  std::string text(std::size_t max) { return p_.ConsumeRandomLengthString(max); }
  std::string rest() { return p_.ConsumeRemainingBytesAsString(); }
  FuzzedDataProvider& provider() { return p_; }

 private:
  FuzzedDataProvider p_;
};

}  // namespace pam::fuzz
