// The MCAP reader (common/io/mcap_reader.hpp), what pam-topic replay opens (issue 26): the input
// written to a file of its own and read to the end. Properties: the reader ends (nullopt) or
// refuses with std::runtime_error, nothing else; every message it returns belongs to a channel it
// has read, and holds no more bytes than the file; it never allocates what the file cannot hold
// (libFuzzer's -malloc_limit_mb, 256 MiB: a 17-byte file once asked for 4 GiB). The seeds
// (tests/fuzz/corpus/mcap_reader) are a file of the project's writer, an uncompressed chunk, a
// zstd chunk (refused by name) and a summary with indexes (skipped).
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "fuzz/fuzz_support.hpp"
#include "io/mcap_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = pam::fuzz::scratch_dir() + "/input.mcap";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) pam::fuzz::fail("cannot write the scratch file");
  if (size > 0 && std::fwrite(data, 1, size, f) != size) pam::fuzz::fail("cannot write the scratch file");
  std::fclose(f);
  try {
    pam::io::McapReader r(path);
    for (std::size_t n = 0;; ++n) {
      PAM_FUZZ_CHECK(n <= size);  // each message takes at least a byte of the file: no endless loop
      const auto m = r.next();
      if (!m) break;
      PAM_FUZZ_CHECK(r.channels().count(m->channel_id) == 1);
      PAM_FUZZ_CHECK(m->data.size() <= size);
    }
  } catch (const std::runtime_error&) {
  }
  return 0;
}
