#include "services/memory/memory_server.hpp"

#include <algorithm>

namespace pam::services {

MemoryServer::MemoryServer(store::ProfileStore& store, std::string rig) : store_(store), rig_(std::move(rig)) {}

Reply MemoryServer::open(const std::string& law, const std::string& config_hash, std::uint32_t width,
                         std::uint64_t samples, const std::string& former_hash) {
  Reply r;
  migrated_ = false;
  former_rig_.clear();
  try {
    if (!store_.find_lineage({rig_, law, config_hash})) {
      // Stored by an earlier release: under the former config hash, and/or under the rig's former
      // name (rig names had '-' until 2026-12-16: sim-rig is now sim_rig). Found, it is re-keyed.
      std::vector<std::string> hashes{config_hash};
      if (!former_hash.empty() && former_hash != config_hash) hashes.push_back(former_hash);
      for (const auto& l : store_.lineages()) {
        if (l.key.law != law || std::find(hashes.begin(), hashes.end(), l.key.config_hash) == hashes.end()) continue;
        std::string as_now = l.key.rig;
        std::replace(as_now.begin(), as_now.end(), '-', '_');
        if (l.key.rig != rig_ && as_now != rig_) continue;
        if (l.key.rig != rig_) former_rig_ = l.key.rig;
        store_.relabel_lineage(l.id, {rig_, law, config_hash});
        migrated_ = true;
        break;
      }
    }
    const auto l = store_.open_lineage({rig_, law, config_hash}, width, samples);
    r.ok = true;
    r.lineage_id = static_cast<std::uint64_t>(l.id);
    last_lineage_ = r.lineage_id;
    // The latest iteration that is whole: a damaged one is quarantined here, so the controller
    // goes on from the last good one instead of failing on it for ever.
    if (const auto good = store_.latest_good(l.id, &quarantined_)) {
      r.iteration = good->iteration;
      r.checksum = good->checksum;
    }
  } catch (const store::StoreFull& e) {
    r.ok = false;
    r.error = e.what();
    r.fatal = true;
  } catch (const store::NewerEncoding& e) {  // retrying cannot help either
    r.ok = false;
    r.error = e.what();
    r.fatal = true;
  } catch (const store::StoreError& e) {
    r.ok = false;
    r.error = e.what();
  }
  return r;
}

Reply MemoryServer::load(std::uint64_t lineage_id, std::uint32_t iteration, std::vector<double>& out) {
  Reply r;
  r.lineage_id = lineage_id;
  try {
    const auto it = iteration == 0 ? store_.latest_good(static_cast<std::int64_t>(lineage_id), &quarantined_)
                                   : store_.load(static_cast<std::int64_t>(lineage_id), iteration);
    if (!it) {
      r.error = "memory: lineage " + std::to_string(lineage_id) + " has no iteration " +
                (iteration == 0 ? std::string("committed") : std::to_string(iteration));
      return r;
    }
    out = it->data;
    r.ok = true;
    r.iteration = it->iteration;
    r.checksum = it->checksum;
  } catch (const store::NewerEncoding& e) {
    r.error = e.what();
    r.fatal = true;
  } catch (const store::StoreError& e) {
    r.error = e.what();
  }
  return r;
}

bool MemoryServer::chunk(const Chunk& c) {
  if (c.chunks == 0 || c.chunk >= c.chunks || !c.data) {  // malformed: no transfer is charged with it
    ++rejected_;
    return false;
  }
  auto it = transfers_.find(c.transfer_id);
  if (it == transfers_.end()) {
    // A handful of transfers (a controller uploads one at a time): what chunks can make memory
    // allocate is bounded by 4 x store::kMaxProfileDoubles doubles.
    while (transfers_.size() >= 4) transfers_.erase(transfers_.begin());
    std::uint64_t size = 0;
    try {
      if (const auto l = store_.lineage_by_id(static_cast<std::int64_t>(c.lineage_id))) size = l->samples * l->width;
    } catch (const store::StoreError&) {
      ++rejected_;
      return false;
    }
    // A chunk for an unknown lineage, or more chunks than the lineage's shape has values: refused
    // before anything is allocated for it.
    if (size == 0 || c.chunks > std::max<std::uint64_t>(1, size)) {
      ++rejected_;
      return false;
    }
    it = transfers_.emplace(c.transfer_id, std::move(spare_)).first;
    spare_ = ProfileAssembler{};
    it->second.expect(c.transfer_id, size, c.lineage_id, c.iteration);
  }
  if (it->second.offer(c) == ChunkResult::Accepted) return true;
  ++rejected_;
  return false;
}

Reply MemoryServer::commit(std::uint64_t lineage_id, std::uint32_t iteration, std::uint64_t transfer_id,
                           std::uint64_t checksum) {
  Reply r;
  r.lineage_id = lineage_id;
  r.transfer_id = transfer_id;
  auto it = transfers_.find(transfer_id);
  if (it == transfers_.end()) {
    r.error = "memory: unknown transfer " + std::to_string(transfer_id) + " (send the profile again)";
    return r;
  }
  ProfileAssembler& t = it->second;
  if (t.lineage_id() != lineage_id || t.iteration() != iteration) {
    r.error = "memory: transfer " + std::to_string(transfer_id) + " is for another lineage or iteration";
  } else if (t.bad()) {
    r.error = "memory: transfer " + std::to_string(transfer_id) + " is corrupt: " + t.why() + " (send it again)";
  } else if (!t.complete()) {
    r.error = "memory: transfer " + std::to_string(transfer_id) + " is incomplete: " + std::to_string(t.received()) +
              " of " + std::to_string(t.chunks()) + " chunks (send it again)";
  } else {
    // The store checks the whole profile against the checksum the controller sent; the one it keeps
    // was computed by the assembler as the chunks came (or, out of order, by the store).
    try {
      if (store_.commit(static_cast<std::int64_t>(lineage_id), iteration, t.data(), checksum, t.checksum())) ++commits_;
      r.ok = true;
      r.iteration = iteration;
      r.checksum = checksum;
    } catch (const store::StoreFull& e) {
      r.error = e.what();
      r.fatal = true;
    } catch (const store::ChecksumMismatch&) {
      r.error = "memory: transfer " + std::to_string(transfer_id) + " does not match its checksum (send it again)";
    } catch (const store::StoreError& e) {
      r.error = e.what();
    }
  }
  if (r.ok || t.bad()) {
    spare_ = std::move(it->second);
    transfers_.erase(it);
  }
  return r;
}

}  // namespace pam::services
