// The chunk assembler (services/common/profile_assembly.hpp): one transfer of a fixed size
// (3 chunks of CHUNK_DOUBLES, the last one short), chunks built from the fuzzer's bytes, mostly
// well formed with one field off. Each chunk's data is a heap block of exactly its `capacity`
// doubles, so a read past it is an ASan report. Properties: an accepted chunk was whole (its
// place, its checksum, its transfer) and its values are where it said; a complete transfer is
// not bad and has every chunk.
#include <cstdint>
#include <memory>
#include <vector>

#include "fuzz/fuzz_support.hpp"
#include "services/common/profile_assembly.hpp"
#include "util/fnv1a.hpp"

using pam::services::Chunk;
using pam::services::ChunkResult;
using pam::services::ProfileAssembler;

namespace {

constexpr std::uint32_t kChunkDoubles = 4096;  // pam_memory.idl CHUNK_DOUBLES
constexpr std::size_t kSize = 2 * kChunkDoubles + 37;
constexpr std::uint32_t kChunks = 3;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  pam::fuzz::Input in(data, size);
  ProfileAssembler a;
  std::uint64_t transfer = 100;
  const std::uint64_t lineage = in.boolean() ? 7 : 0;  // 0: taken from the first chunk
  const std::uint32_t iteration = in.boolean() ? 3 : 0;
  a.expect(transfer, kSize, lineage, iteration);

  for (int op = 0; op < 64 && !in.empty(); ++op) {
    if (in.pick(32) == 0) {  // a new attempt: the same assembler, another transfer
      transfer = in.near<std::uint64_t>(transfer + 1);
      a.expect(transfer, kSize, lineage, iteration);
      PAM_FUZZ_CHECK(!a.bad() && !a.complete() && a.received() == 0 && a.data().size() == kSize);
      continue;
    }
    Chunk c;
    c.transfer_id = in.near<std::uint64_t>(transfer);
    c.lineage_id = in.near<std::uint64_t>(7);
    c.iteration = in.near<std::uint32_t>(3);
    c.chunks = in.near<std::uint32_t>(kChunks);
    c.chunk = in.near<std::uint32_t>(in.in<std::uint32_t>(0, kChunks - 1));
    const std::uint64_t place = static_cast<std::uint64_t>(c.chunk) * kChunkDoubles;
    c.offset = in.near<std::uint64_t>(place);
    const std::uint64_t whole = place < kSize ? std::min<std::uint64_t>(kChunkDoubles, kSize - place) : 0;
    c.count = in.near<std::uint32_t>(static_cast<std::uint32_t>(whole));
    // The message's array: CHUNK_DOUBLES on the wire, less here at times (a read past it is caught).
    c.capacity = in.pick(4) == 0 ? in.in<std::uint32_t>(0, kChunkDoubles) : kChunkDoubles;
    auto block = std::make_unique<double[]>(c.capacity ? c.capacity : 1);
    const double base = in.real(1e3);
    const double step = in.real_near(0.5);
    for (std::uint32_t i = 0; i < c.capacity; ++i) block[i] = base + step * static_cast<double>(i);
    c.data = in.pick(64) == 0 ? nullptr : block.get();
    const std::size_t summed = std::min(c.count, c.capacity);
    c.checksum = pam::util::profile_checksum(block.get(), summed);
    if (in.pick(8) == 0) c.checksum = in.integral<std::uint64_t>();

    const std::uint32_t before = a.received();
    const ChunkResult r = a.offer(c);
    if (c.transfer_id != a.transfer_id()) PAM_FUZZ_CHECK(r == ChunkResult::Ignored);
    if (r == ChunkResult::Accepted) {
      PAM_FUZZ_CHECK(c.data != nullptr && c.chunks > 0 && c.chunk < c.chunks);
      PAM_FUZZ_CHECK(c.count <= c.capacity && c.offset <= kSize && c.count <= kSize - c.offset);
      PAM_FUZZ_CHECK(c.checksum == pam::util::profile_checksum(c.data, c.count));
      PAM_FUZZ_CHECK(c.lineage_id == a.lineage_id() && c.iteration == a.iteration());
      for (std::uint32_t i = 0; i < c.count; ++i) {
        const double want = c.data[i], got = a.data()[c.offset + i];
        PAM_FUZZ_CHECK(std::memcmp(&want, &got, sizeof want) == 0);
      }
      PAM_FUZZ_CHECK(a.received() == before || a.received() == before + 1);
    } else {
      PAM_FUZZ_CHECK(a.received() == before);
    }
    if (r == ChunkResult::Rejected) PAM_FUZZ_CHECK(a.bad() && !a.why().empty());
    PAM_FUZZ_CHECK(a.received() <= a.chunks());
    PAM_FUZZ_CHECK(a.data().size() == kSize);
    if (a.complete()) PAM_FUZZ_CHECK(!a.bad() && a.received() == a.chunks() && a.chunks() > 0);
  }
  return 0;
}
