// pam-memory's request handling, apart from DDS: lineages, uploads assembled from chunks (each
// chunk checksummed; a corrupt, misplaced or missing chunk fails the transfer), commits of whole
// iterations, and downloads cut into chunks.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "config/experiment.hpp"
#include "services/common/domain.hpp"
#include "services/common/profile_assembly.hpp"
#include "store/profile_store.hpp"

namespace pam::services {

// The store's retention from the experiment's memory.retention.* keys (validated by the schema).
inline store::Retention retention_of(const config::Experiment& e) {
  return {static_cast<std::uint32_t>(e.retention.keep_latest), static_cast<std::uint32_t>(e.retention.keep_every),
          static_cast<std::uint64_t>(e.retention.max_mb) * 1000000u};
}

class MemoryServer {
 public:
  MemoryServer(store::ProfileStore& store, std::string rig);

  // The lineage (rig, law, config_hash), created if there is none. When there is none but one under
  // `former_hash` (the same experiment's hash by the identity's former formula), that one is
  // re-keyed and continued: what was learned before an upgrade is found again.
  Reply open(const std::string& law, const std::string& config_hash, std::uint32_t width, std::uint64_t samples,
             const std::string& former_hash = "");
  // LOAD / LOAD_LATEST (iteration 0): the profile to send, in `out`.
  Reply load(std::uint64_t lineage_id, std::uint32_t iteration, std::vector<double>& out);
  // An upload chunk. Returns false (and counts it) when it is rejected.
  bool chunk(const Chunk& c);
  Reply commit(std::uint64_t lineage_id, std::uint32_t iteration, std::uint64_t transfer_id, std::uint64_t checksum);

  std::uint64_t commits() const noexcept { return commits_; }
  std::uint64_t rejected_chunks() const noexcept { return rejected_; }
  std::uint64_t last_lineage() const noexcept { return last_lineage_; }
  // The last open() continued a lineage found under its former hash.
  bool last_open_migrated() const noexcept { return migrated_; }
  // The rig name the last migrated lineage was stored under, if that changed (else empty).
  const std::string& last_open_former_rig() const noexcept { return former_rig_; }
  // Iterations found damaged by open() or load() and quarantined since the last call (the lineage
  // goes on from its last good iteration); taken once.
  std::vector<store::QuarantinedIteration> take_quarantined() { return std::exchange(quarantined_, {}); }

 private:
  store::ProfileStore& store_;
  std::string rig_;
  std::map<std::uint64_t, ProfileAssembler> transfers_;  // by transfer id
  // The last finished transfer's assembler, for the next one: its 30.8 MB buffer (blf at 0.1 ms)
  // is not given back and faulted in again for every upload.
  ProfileAssembler spare_;
  std::uint64_t commits_ = 0, rejected_ = 0, last_lineage_ = 0;
  bool migrated_ = false;
  std::string former_rig_;
  std::vector<store::QuarantinedIteration> quarantined_;
};

}  // namespace pam::services
