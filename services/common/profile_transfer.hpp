// Cutting a profile into ProfileChunk messages and putting it back together, for both ends of
// memory/upload and memory/download.
#pragma once

#include <algorithm>
#include <chrono>
#include <thread>
#include <cstdint>
#include <vector>

#include "dds/dds_context.hpp"
#include "pam_memoryPubSubTypes.h"
#include "util/fnv1a.hpp"

namespace pam::services {

// How many chunks a profile of `size` doubles takes (at least one).
inline std::size_t chunk_count(std::size_t size) {
  return std::max<std::size_t>(1, (size + msg::CHUNK_DOUBLES - 1) / msg::CHUNK_DOUBLES);
}

// Chunk i of a profile: its slice of the data, its place and its checksum.
inline void fill_chunk(msg::ProfileChunk& c, std::uint64_t lineage_id, std::uint32_t iteration, std::uint64_t transfer_id,
                       const std::vector<double>& data, std::size_t i) {
  const std::size_t per = msg::CHUNK_DOUBLES;
  const std::size_t offset = i * per;
  const std::size_t count = std::min(per, data.size() - offset);
  c.lineage_id(lineage_id);
  c.iteration(iteration);
  c.transfer_id(transfer_id);
  c.chunk(static_cast<std::uint32_t>(i));
  c.chunks(static_cast<std::uint32_t>(chunk_count(data.size())));
  c.count(static_cast<std::uint32_t>(count));
  c.offset(offset);
  c.checksum(util::profile_checksum(data.data() + offset, count));
  std::copy(data.begin() + static_cast<std::ptrdiff_t>(offset),
            data.begin() + static_cast<std::ptrdiff_t>(offset + count), c.data().begin());
}

// Publishes a whole profile; false if a chunk could not be written for 5 s (the reader is gone or stuck).
inline bool send_profile(bus::Writer<msg::ProfileChunk>& w, std::uint64_t lineage_id, std::uint32_t iteration,
                         std::uint64_t transfer_id, const std::vector<double>& data) {
  const std::size_t chunks = chunk_count(data.size());
  msg::ProfileChunk c;
  for (std::size_t i = 0; i < chunks; ++i) {
    fill_chunk(c, lineage_id, iteration, transfer_id, data, i);
    // A full history (the reader has not acknowledged enough yet) fails the write at once here
    // rather than blocking: wait a little and try again, for up to 5 s per chunk.
    bool written = false;
    for (int attempt = 0; attempt < 500 && !written; ++attempt) {
      written = w.write(c);
      if (!written) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (!written) return false;
  }
  return true;
}

// Receives one transfer; every chunk is checked against its checksum and its place.
class ProfileAssembler {
 public:
  void expect(std::uint64_t transfer_id, std::size_t size) {
    transfer_id_ = transfer_id;
    data_.assign(size, 0.0);
    received_.clear();
    count_ = 0;
    bad_ = false;
  }
  // Returns true once the transfer is complete.
  bool add(const msg::ProfileChunk& c) {
    if (c.transfer_id() != transfer_id_) return false;
    if (received_.empty()) received_.assign(c.chunks(), false);
    if (c.chunks() != received_.size() || c.chunk() >= c.chunks() || c.count() > msg::CHUNK_DOUBLES ||
        c.offset() > data_.size() || c.count() > data_.size() - c.offset() ||
        util::profile_checksum(c.data().data(), c.count()) != c.checksum()) {
      bad_ = true;
      return false;
    }
    std::copy(c.data().begin(), c.data().begin() + c.count(), data_.begin() + static_cast<std::ptrdiff_t>(c.offset()));
    if (!received_[c.chunk()]) {
      received_[c.chunk()] = true;
      ++count_;
    }
    return complete();
  }
  bool complete() const { return !bad_ && !received_.empty() && count_ == received_.size(); }
  bool bad() const { return bad_; }
  std::vector<double>& data() { return data_; }

 private:
  std::uint64_t transfer_id_ = 0;
  std::vector<double> data_;
  std::vector<bool> received_;
  std::size_t count_ = 0;
  bool bad_ = false;
};

}  // namespace pam::services
