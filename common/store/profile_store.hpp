// The iteration-domain parameter store of pam-memory: one SQLite file (WAL, synchronous FULL).
// A profile is the samples x width doubles a law learned in one iteration. Profiles are kept per
// lineage (rig, law, hash of the law's configuration), so a profile learned under one
// configuration is never served to another. An iteration is committed whole, in one transaction,
// with a checksum that is verified on every read; a half-written iteration never becomes visible.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

struct sqlite3;

#include "store/profile_codec.hpp"
#include "store/retention_policy.hpp"
#include "util/fnv1a.hpp"

namespace pam::store {

class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// commit() with an expected checksum that the profile does not have.
class ChecksumMismatch : public StoreError {
 public:
  using StoreError::StoreError;
};
// A stored iteration that fails its checksum or is truncated: the file is damaged there.
class DamagedIteration : public StoreError {
 public:
  using StoreError::StoreError;
};
// A stored iteration in an encoding this release does not know: written by a newer release
// (after a rollback of the software). Not damage: nothing is quarantined, pam-memory exits 2.
class NewerEncoding : public StoreError {
 public:
  using StoreError::StoreError;
};
// The disk (or the size limit) is full: nothing more can be committed until space is freed.
// Retrying does not help; the message says what to do.
class StoreFull : public StoreError {
 public:
  using StoreError::StoreError;
};

// The most iterations latest_good() quarantines in one call: more damaged ones in a row than this
// is not a damaged row but a damaged file (or a bug), and emptying the lineage would throw away
// what was learned; it stops with a StoreError that says so, and nothing more is moved.
constexpr int kMaxQuarantinedInOneOpen = 3;

// The largest profile a lineage may hold (2^25 doubles, 256 MiB: 600,000 samples of the adaptive
// laws' 55 values): a declared shape beyond it is refused, so no request can make the store
// allocate without bound.
constexpr std::uint64_t kMaxProfileDoubles = std::uint64_t{1} << 25;

struct LineageKey {
  std::string rig;
  std::string law;
  std::string config_hash;
};

struct Lineage {
  std::int64_t id = 0;
  LineageKey key;
  std::uint32_t width = 0;             // doubles per sample
  std::uint64_t samples = 0;           // samples per iteration
  std::string created_at;              // UTC, ISO 8601
  std::uint32_t iterations = 0;        // committed iterations
  std::uint32_t latest_iteration = 0;  // 0 when none
};

struct StoredIteration {
  std::uint32_t iteration = 0;
  std::uint64_t checksum = 0;
  std::string committed_at;
  std::vector<double> data;  // samples x width, sample-major
};

// An iteration moved out of the lineage because it was damaged; its bytes are kept for inspection.
struct QuarantinedIteration {
  std::int64_t lineage_id = 0;
  std::uint32_t iteration = 0;
  std::string reason;
  std::string quarantined_at;
};

struct IterationInfo {
  std::uint32_t iteration = 0;
  std::uint64_t checksum = 0;
  std::uint64_t bytes = 0;
  std::string committed_at;
};

// FNV-1a 64 over the bytes of the doubles: the checksum stored with and checked on every profile
// (common/util/fnv1a.hpp, shared with the transfer).
using util::profile_checksum;

class ProfileStore {
 public:
  enum class Open { CreateIfMissing, MustExist };
  // Opens the database file (the tools: MustExist, so a typo is not a new empty database).
  // Throws StoreError with the path and SQLite's message.
  explicit ProfileStore(const std::string& path, Open mode = Open::CreateIfMissing);
  ~ProfileStore();
  ProfileStore(const ProfileStore&) = delete;
  ProfileStore& operator=(const ProfileStore&) = delete;

  // The lineage of key, created if absent. An existing lineage with another width or sample count
  // is refused (StoreError): same key, different shape means the configuration hash is wrong.
  Lineage open_lineage(const LineageKey& key, std::uint32_t width, std::uint64_t samples);
  std::optional<Lineage> find_lineage(const LineageKey& key);
  std::optional<Lineage> lineage_by_id(std::int64_t id);
  // Gives lineage `id` a new configuration hash (the lineage identity changed its formula): its
  // iterations stay. Throws StoreError if another lineage already has that key.
  void rekey_lineage(std::int64_t id, const std::string& config_hash);
  // Gives lineage `id` a whole new key (a rig renamed: `sim_rig` became `sim_rig`); its iterations
  // stay. Throws StoreError if another lineage already has that key.
  void relabel_lineage(std::int64_t id, const LineageKey& key);
  std::vector<Lineage> lineages();

  // Commits iteration `iteration` of a lineage whole, in one transaction. Refuses (StoreError) a
  // wrong size, a non-finite value, or an iteration that is not latest + 1 - except that committing
  // the latest iteration again with the same checksum is accepted as a duplicate and changes nothing
  // (returns false); a different profile for a committed iteration is refused. Returns true when written.
  bool commit(std::int64_t lineage_id, std::uint32_t iteration, const std::vector<double>& data);
  // The same, for a profile that travelled with its checksum: the one the store computes to keep
  // is compared with it (ChecksumMismatch, nothing written, if they differ).
  // `computed`, when given, is profile_checksum(data) as the caller computed it from these very
  // bytes (pam-memory's assembler, while the chunks arrived), so that the store does not read the
  // profile once more for it (40 ms for 30.8 MB).
  bool commit(std::int64_t lineage_id, std::uint32_t iteration, const std::vector<double>& data,
              std::uint64_t expected_checksum, std::optional<std::uint64_t> computed = std::nullopt);

  // The latest (or a named) committed iteration, checksum verified (DamagedIteration if it does not match).
  std::optional<StoredIteration> latest(std::int64_t lineage_id);
  // The latest iteration that passes its checksum. Each damaged one above it is quarantined (moved
  // out of the lineage, in one transaction, with the reason) and listed in `quarantined`: the
  // lineage goes on from the last good iteration. At most kMaxQuarantinedInOneOpen of them: past
  // that a StoreError, the rest left in place. An iteration of a newer encoding: NewerEncoding.
  std::optional<StoredIteration> latest_good(std::int64_t lineage_id, std::vector<QuarantinedIteration>* quarantined);
  // Puts quarantined iteration `iteration` of a lineage back (pam-memory restore), checksum
  // verified first: only the one after the lineage's latest iteration (iterations committed since
  // the quarantine were learned from its predecessor; one further up from the ones between).
  // Throws StoreError naming what stops it; returns the restored iteration's checksum.
  std::uint64_t restore(std::int64_t lineage_id, std::uint32_t iteration);
  // The iterations quarantined so far (all lineages when lineage_id is 0).
  std::vector<QuarantinedIteration> quarantined(std::int64_t lineage_id = 0);
  // NewerEncoding when any stored iteration is in an encoding this release does not read (a file
  // written by a newer release, found at start instead of on the first load).
  void check_encodings();
  // Every stored iteration checked against its checksum; the damaged ones, nothing changed.
  std::vector<QuarantinedIteration> verify();
  std::optional<StoredIteration> load(std::int64_t lineage_id, std::uint32_t iteration);
  std::vector<IterationInfo> iterations(std::int64_t lineage_id);

  // Deletes a lineage and all its iterations. Returns false if it did not exist.
  bool delete_lineage(std::int64_t lineage_id);
  // Writes one iteration as CSV (sample, then one column per profile entry), the columns named
  // `columns` when there is one name per entry (the law's math::ProfileLayout), else p0, p1, ...
  void export_csv(std::int64_t lineage_id, std::uint32_t iteration, const std::string& path,
                  const std::vector<std::string>& columns = {});

  const std::string& path() const noexcept { return path_; }
  // The file may not grow beyond `bytes` (SQLite's max_page_count): a commit past it is StoreFull,
  // as on a full disk. For a user's cap, and the tests of a full disk.
  void limit_size(std::uint64_t bytes);

  // What the store keeps (memory.retention.*: Retention, retention_policy.hpp), applied after each
  // commit, in the commit's transaction (quarantined iterations are not counted: they are no longer
  // in their lineage). The oldest iterations the policy gives up are deleted and their pages given
  // back to the file system (incremental vacuum), and after each commit the WAL is checkpointed and
  // truncated by a thread of the store's own, on a second connection (the commit returns once the
  // WAL is on disk: durable; the copy into the file does not delay the reply), so the file and its
  // -wal stay bounded. Without a call, everything is kept (the tools). Throws StoreError for
  // keep_latest < 2.
  using Retention = store::Retention;
  void set_retention(Retention r);
  // Returns once the checkpoint after the last commit is done (the benchmark and tests measure the
  // files then).
  void wait_for_checkpoint();

 private:
  std::optional<Retention> retention_;
  // Deletes what retention_ no longer keeps once an iteration of `incoming` bytes is added to
  // `lineage_id` (inside the commit's transaction). Returns how many were deleted.
  std::size_t prune(std::int64_t lineage_id, std::uint64_t incoming);
  bool commit_checked(std::int64_t lineage_id, std::uint32_t iteration, const std::vector<double>& data,
                      std::optional<std::uint64_t> expected, std::optional<std::uint64_t> computed);
  void quarantine(std::int64_t lineage_id, std::uint32_t iteration, const std::string& reason);
  void exec(const char* sql);
  std::string path_;
  sqlite3* db_ = nullptr;
  ProfileEncoder encoder_;  // its buffers kept from one commit to the next
  // The checkpointer (set_retention starts it): a second connection, woken after each commit.
  void checkpoint_loop();
  sqlite3* checkpoint_db_ = nullptr;
  std::thread checkpointer_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  bool checkpoint_pending_ = false, checkpoint_running_ = false, stopping_ = false;
};

}  // namespace pam::store
