#include "services/memory/memory_server.hpp"

namespace pam::services {

MemoryServer::MemoryServer(store::ProfileStore& store, std::string rig) : store_(store), rig_(std::move(rig)) {}

Reply MemoryServer::open(const std::string& law, const std::string& config_hash, std::uint32_t width,
                         std::uint64_t samples, const std::string& former_hash) {
  Reply r;
  migrated_ = false;
  try {
    if (!former_hash.empty() && former_hash != config_hash && !store_.find_lineage({rig_, law, config_hash})) {
      if (const auto former = store_.find_lineage({rig_, law, former_hash})) {
        store_.rekey_lineage(former->id, config_hash);
        migrated_ = true;
      }
    }
    const auto l = store_.open_lineage({rig_, law, config_hash}, width, samples);
    r.ok = true;
    r.lineage_id = static_cast<std::uint64_t>(l.id);
    r.iteration = l.latest_iteration;
    last_lineage_ = r.lineage_id;
    if (l.latest_iteration > 0) {
      for (const auto& info : store_.iterations(l.id))
        if (info.iteration == l.latest_iteration) r.checksum = info.checksum;
    }
  } catch (const store::StoreError& e) {
    r.error = e.what();
  }
  return r;
}

Reply MemoryServer::load(std::uint64_t lineage_id, std::uint32_t iteration, std::vector<double>& out) {
  Reply r;
  r.lineage_id = lineage_id;
  try {
    const auto it = iteration == 0 ? store_.latest(static_cast<std::int64_t>(lineage_id))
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
  } catch (const store::StoreError& e) {
    r.error = e.what();
  }
  return r;
}

bool MemoryServer::chunk(const Chunk& c) {
  auto reject = [&](Transfer* t, const std::string& why) {
    ++rejected_;
    if (t) {
      t->bad = true;
      t->why = why;
    }
    return false;
  };
  if (c.chunks == 0 || c.chunk >= c.chunks || !c.data) return reject(nullptr, "malformed chunk");
  auto it = transfers_.find(c.transfer_id);
  if (it == transfers_.end()) {
    // Keep a handful of transfers: a controller uploads one at a time.
    while (transfers_.size() >= 4) transfers_.erase(transfers_.begin());
    try {
      const auto l = store_.lineages();
      std::uint64_t size = 0;
      for (const auto& x : l)
        if (static_cast<std::uint64_t>(x.id) == c.lineage_id) size = x.samples * x.width;
      if (size == 0) return reject(nullptr, "chunk for an unknown lineage");
      Transfer t;
      t.lineage_id = c.lineage_id;
      t.iteration = c.iteration;
      t.chunks = c.chunks;
      t.received.assign(c.chunks, false);
      t.data.assign(size, 0.0);
      it = transfers_.emplace(c.transfer_id, std::move(t)).first;
    } catch (const store::StoreError&) {
      return reject(nullptr, "store error");
    }
  }
  Transfer& t = it->second;
  if (c.lineage_id != t.lineage_id || c.iteration != t.iteration || c.chunks != t.chunks)
    return reject(&t, "chunk " + std::to_string(c.chunk) + " does not belong to this transfer");
  // Written so that a huge offset cannot wrap around the sum.
  if (c.count > c.capacity || c.offset > t.data.size() || c.count > t.data.size() - c.offset)
    return reject(&t, "chunk " + std::to_string(c.chunk) + " runs past the profile or its message");
  if (store::profile_checksum(c.data, c.count) != c.checksum)
    return reject(&t, "chunk " + std::to_string(c.chunk) + " fails its checksum");
  std::copy(c.data, c.data + c.count, t.data.begin() + static_cast<std::ptrdiff_t>(c.offset));
  if (!t.received[c.chunk]) {
    t.received[c.chunk] = true;
    ++t.received_count;
  }
  return true;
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
  Transfer& t = it->second;
  if (t.lineage_id != lineage_id || t.iteration != iteration) {
    r.error = "memory: transfer " + std::to_string(transfer_id) + " is for another lineage or iteration";
  } else if (t.bad) {
    r.error = "memory: transfer " + std::to_string(transfer_id) + " is corrupt: " + t.why + " (send it again)";
  } else if (t.received_count != t.chunks) {
    r.error = "memory: transfer " + std::to_string(transfer_id) + " is incomplete: " + std::to_string(t.received_count) +
              " of " + std::to_string(t.chunks) + " chunks (send it again)";
  } else if (store::profile_checksum(t.data.data(), t.data.size()) != checksum) {
    r.error = "memory: transfer " + std::to_string(transfer_id) + " does not match its checksum (send it again)";
  } else {
    try {
      if (store_.commit(static_cast<std::int64_t>(lineage_id), iteration, t.data)) ++commits_;
      r.ok = true;
      r.iteration = iteration;
      r.checksum = checksum;
    } catch (const store::StoreError& e) {
      r.error = e.what();
    }
  }
  if (r.ok || t.bad) transfers_.erase(it);
  return r;
}

}  // namespace pam::services
