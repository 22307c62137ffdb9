// What pam-memory's store keeps (memory.retention.*), as a pure function of what is stored: no
// SQLite. ProfileStore::prune reads the rows, asks retention_deletes, and deletes what it answers,
// in the commit's transaction (profile_store_retention.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace pam::store {

// Of every lineage its `keep_latest` latest iterations (at least 2, so that a damaged latest one
// falls back to the one before) and every iteration that is a multiple of `keep_every` (0: none);
// the others, newest first, while all stored iterations (of every lineage) fit in `max_bytes`
// (0: no limit, every iteration kept).
struct Retention {
  std::uint32_t keep_latest = 2;
  std::uint32_t keep_every = 0;
  std::uint64_t max_bytes = 0;
};

// Whether iteration k, the rank-th newest of its lineage (0: the latest), is kept whatever the size.
constexpr bool always_kept(const Retention& r, std::uint32_t k, std::size_t rank) noexcept {
  return rank < r.keep_latest || (r.keep_every > 0 && k % r.keep_every == 0);
}

// One stored iteration, as the policy sees it.
struct StoredRow {
  std::int64_t lineage = 0;
  std::uint32_t iteration = 0;
  std::uint64_t bytes = 0;
  std::string committed_at;  // ISO 8601 (SQLite's datetime): sorts as the time it says
};

// The (lineage, iteration) to delete, oldest first, once an iteration of `incoming` bytes of
// `committing` is added to `rows` (every stored iteration, of each lineage the newest first; the
// incoming one counts as its lineage's latest). Nothing when max_bytes is 0.
std::vector<std::pair<std::int64_t, std::uint32_t>> retention_deletes(const std::vector<StoredRow>& rows,
                                                                      const Retention& r, std::int64_t committing,
                                                                      std::uint64_t incoming);

}  // namespace pam::store
