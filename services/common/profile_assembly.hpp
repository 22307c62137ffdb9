// Putting a profile back together from its chunks: the one re-assembler, for both ends of the
// transfer (pam-memory's uploads, pam-controller's downloads). No DDS: a Chunk points into the
// message's array (wire::view() makes one of a msg::ProfileChunk).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace pam::services {

// One chunk of a transfer, as the wire carries it (pam_memory.idl ProfileChunk).
struct Chunk {
  std::uint64_t lineage_id = 0;
  std::uint32_t iteration = 0;
  std::uint64_t transfer_id = 0;
  std::uint32_t chunk = 0;
  std::uint32_t chunks = 0;
  std::uint32_t count = 0;
  std::uint64_t offset = 0;
  std::uint64_t checksum = 0;
  const double* data = nullptr;
  std::uint32_t capacity = UINT32_MAX;  // doubles available at data (the message's array size)
};

// Doubles per chunk: CHUNK_DOUBLES of pam_memory.idl (checked in services/common/wire.cpp).
constexpr std::size_t kChunkDoubles = 4096;
// How many chunks a profile of `size` doubles takes (at least one).
std::size_t chunk_count(std::size_t size) noexcept;
// Chunk i of a profile: its slice of `data` (a view into it), its place and its checksum.
Chunk chunk_of(std::uint64_t lineage_id, std::uint32_t iteration, std::uint64_t transfer_id,
               const std::vector<double>& data, std::size_t i) noexcept;
// Cuts a whole profile into chunks and hands each to `write`. A write that fails (a full history:
// the reader has not acknowledged enough yet) is tried again after `pause()`, up to 500 times per
// chunk (5 s with a 10 ms pause). False when a chunk could not be written (the reader is gone or stuck).
bool send_profile(const std::function<bool(const Chunk&)>& write, const std::function<void()>& pause,
                  std::uint64_t lineage_id, std::uint32_t iteration, std::uint64_t transfer_id,
                  const std::vector<double>& data);

enum class ChunkResult { Ignored, Accepted, Rejected };

// Receives one transfer; every chunk is checked against its checksum and its place, and against
// the lineage and iteration of the transfer. A rejected chunk marks the transfer bad until the
// next expect(): it is sent again whole.
class ProfileAssembler {
 public:
  // A transfer of `size` doubles. Its lineage and iteration: those given, or (0) those of its
  // first chunk.
  void expect(std::uint64_t transfer_id, std::size_t size, std::uint64_t lineage_id = 0, std::uint32_t iteration = 0);
  // Ignored: another transfer. Rejected: malformed, misplaced, of another lineage or iteration,
  // or failing its checksum (why() says which).
  ChunkResult offer(const Chunk& c);
  // offer(), then: is the transfer complete?
  bool add(const Chunk& c) {
    offer(c);
    return complete();
  }
  bool complete() const { return !bad_ && !received_.empty() && count_ == received_.size(); }
  bool bad() const { return bad_; }
  const std::string& why() const { return why_; }
  std::uint64_t transfer_id() const { return transfer_id_; }
  std::uint64_t lineage_id() const { return lineage_id_; }
  std::uint32_t iteration() const { return iteration_; }
  std::uint32_t chunks() const { return static_cast<std::uint32_t>(received_.size()); }
  std::uint32_t received() const { return static_cast<std::uint32_t>(count_); }
  std::vector<double>& data() { return data_; }
  // The checksum of the whole profile (util::profile_checksum of data()) when the transfer is
  // complete and its chunks came in order (as a writer sends them), computed while they were
  // checked: the receiver need not read the profile again. Nothing otherwise.
  std::optional<std::uint64_t> checksum() const {
    if (!complete() || !in_order_ || next_offset_ != data_.size()) return std::nullopt;
    return running_;
  }

 private:
  ChunkResult reject(const std::string& why);
  std::uint64_t transfer_id_ = 0, lineage_id_ = 0;
  std::uint32_t iteration_ = 0;
  std::vector<double> data_;
  std::vector<bool> received_;
  std::size_t count_ = 0;
  std::uint64_t running_ = 0;    // FNV-1a state over the chunks so far, in order
  std::size_t next_offset_ = 0;  // the offset the next chunk in order has
  bool in_order_ = true;
  bool bad_ = false;
  std::string why_;
};

}  // namespace pam::services
