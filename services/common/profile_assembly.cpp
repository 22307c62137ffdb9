#include "services/common/profile_assembly.hpp"

#include <algorithm>

#include "util/fnv1a.hpp"

namespace pam::services {

std::size_t chunk_count(std::size_t size) noexcept {
  return std::max<std::size_t>(1, (size + kChunkDoubles - 1) / kChunkDoubles);
}

Chunk chunk_of(std::uint64_t lineage_id, std::uint32_t iteration, std::uint64_t transfer_id,
               const std::vector<double>& data, std::size_t i) noexcept {
  const std::size_t offset = i * kChunkDoubles;
  const std::size_t count = offset < data.size() ? std::min(kChunkDoubles, data.size() - offset) : 0;
  Chunk c;
  c.lineage_id = lineage_id;
  c.iteration = iteration;
  c.transfer_id = transfer_id;
  c.chunk = static_cast<std::uint32_t>(i);
  c.chunks = static_cast<std::uint32_t>(chunk_count(data.size()));
  c.count = static_cast<std::uint32_t>(count);
  c.offset = offset;
  c.checksum = util::profile_checksum(data.data() + (count ? offset : 0), count);
  c.data = data.data() + (count ? offset : 0);
  c.capacity = static_cast<std::uint32_t>(count);
  return c;
}

bool send_profile(const std::function<bool(const Chunk&)>& write, const std::function<void()>& pause,
                  std::uint64_t lineage_id, std::uint32_t iteration, std::uint64_t transfer_id,
                  const std::vector<double>& data) {
  const std::size_t chunks = chunk_count(data.size());
  for (std::size_t i = 0; i < chunks; ++i) {
    const Chunk c = chunk_of(lineage_id, iteration, transfer_id, data, i);
    bool written = false;
    for (int attempt = 0; attempt < 500 && !written; ++attempt) {
      written = write(c);
      if (!written) pause();
    }
    if (!written) return false;
  }
  return true;
}

void ProfileAssembler::expect(std::uint64_t transfer_id, std::size_t size, std::uint64_t lineage_id,
                              std::uint32_t iteration) {
  transfer_id_ = transfer_id;
  lineage_id_ = lineage_id;
  iteration_ = iteration;
  data_.assign(size, 0.0);
  received_.clear();
  count_ = 0;
  running_ = util::kFnvOffset;
  next_offset_ = 0;
  in_order_ = true;
  bad_ = false;
  why_.clear();
}

ChunkResult ProfileAssembler::reject(const std::string& why) {
  if (!bad_) why_ = why;
  bad_ = true;
  return ChunkResult::Rejected;
}

ChunkResult ProfileAssembler::offer(const Chunk& c) {
  if (c.transfer_id != transfer_id_) return ChunkResult::Ignored;
  // (The reason is built only for a rejected chunk: this runs for every chunk of every transfer.)
  const auto which = [&c] { return "chunk " + std::to_string(c.chunk); };
  if (c.chunks == 0 || c.chunk >= c.chunks || !c.data) return reject("malformed chunk");
  // A transfer has at most one chunk per value (found by fuzzing: one chunk declaring 2^32 - 1
  // chunks made the assembler allocate 512 MiB for its bookkeeping before any other check).
  if (c.chunks > std::max<std::size_t>(1, data_.size()))
    return reject(which() + " declares more chunks than the profile has values");
  if (received_.empty()) {
    received_.assign(c.chunks, false);
    if (lineage_id_ == 0) lineage_id_ = c.lineage_id;
    if (iteration_ == 0) iteration_ = c.iteration;
  }
  if (c.lineage_id != lineage_id_ || c.iteration != iteration_ || c.chunks != received_.size())
    return reject(which() + " does not belong to this transfer");
  // Written so that a huge offset cannot wrap around the sum.
  if (c.count > c.capacity || c.offset > data_.size() || c.count > data_.size() - c.offset)
    return reject(which() + " runs past the profile or its message");
  std::uint64_t own = util::kFnvOffset;
  if (in_order_ && c.offset == next_offset_ && !received_[c.chunk]) {
    std::uint64_t running = running_;
    util::fnv1a_two(c.data, c.count * sizeof(double), own, running);
    if (own != c.checksum) return reject(which() + " fails its checksum");
    running_ = running;
    next_offset_ += c.count;
  } else {
    in_order_ = false;  // a chunk again or out of place: the whole checksum is computed at the end
    if (util::profile_checksum(c.data, c.count) != c.checksum) return reject(which() + " fails its checksum");
  }
  std::copy(c.data, c.data + c.count, data_.begin() + static_cast<std::ptrdiff_t>(c.offset));
  if (!received_[c.chunk]) {
    received_[c.chunk] = true;
    ++count_;
  }
  return ChunkResult::Accepted;
}

}  // namespace pam::services
