// ProfileStore's retention: what is kept after each commit (prune, the size limit) and the thread
// that checkpoints the WAL.
#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "store/profile_store.hpp"
#include "store/retention_policy.hpp"
#include "store/sqlite_statement.hpp"

namespace pam::store {

using sql::from_db;
using sql::Statement;
using sql::to_db;

void ProfileStore::checkpoint_loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return checkpoint_pending_ || stopping_; });
    if (stopping_) return;
    checkpoint_pending_ = false;
    checkpoint_running_ = true;
    lock.unlock();
    // A checkpoint that cannot finish now (busy) is done again after the next commit; the WAL's
    // autocheckpoint stays on as the last resort.
    sqlite3_exec(checkpoint_db_, "PRAGMA wal_checkpoint(TRUNCATE)", nullptr, nullptr, nullptr);
    lock.lock();
    checkpoint_running_ = false;
    done_.notify_all();
  }
}

void ProfileStore::wait_for_checkpoint() {
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [this] { return !checkpointer_.joinable() || (!checkpoint_pending_ && !checkpoint_running_); });
}

void ProfileStore::set_retention(Retention r) {
  if (r.keep_latest < 2)
    throw StoreError(
        "store: retention keeps at least the 2 latest iterations (a damaged latest one falls back to the "
        "one before), not " +
        std::to_string(r.keep_latest));
  // Space is given back only with incremental auto-vacuum, which an existing file gets by one VACUUM.
  std::int64_t mode = 0;
  {
    Statement q(db_, "PRAGMA auto_vacuum");
    q.step();
    mode = q.integer(0);
  }  // finalized: VACUUM refuses to run beside an open statement
  if (mode != 2) {
    exec("PRAGMA auto_vacuum = INCREMENTAL");
    exec("VACUUM");
  }
  exec("PRAGMA journal_size_limit = 4194304");  // a -wal left after a checkpoint: at most 4 MiB
  retention_ = r;
  if (checkpointer_.joinable()) return;
  if (sqlite3_open_v2(path_.c_str(), &checkpoint_db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_FULLMUTEX, nullptr) !=
      SQLITE_OK) {
    const std::string msg = checkpoint_db_ ? sqlite3_errmsg(checkpoint_db_) : "out of memory";
    sqlite3_close(checkpoint_db_);
    checkpoint_db_ = nullptr;
    throw StoreError("store: cannot open " + path_ + " for its checkpoints: " + msg);
  }
  sqlite3_busy_timeout(checkpoint_db_, 5000);
  checkpointer_ = std::thread([this] { checkpoint_loop(); });
}

std::vector<std::pair<std::int64_t, std::uint32_t>> retention_deletes(const std::vector<StoredRow>& rows,
                                                                      const Retention& r, std::int64_t committing,
                                                                      std::uint64_t incoming) {
  std::vector<const StoredRow*> others;  // not kept whatever the size
  std::uint64_t total = incoming;
  std::int64_t lineage = 0;
  std::size_t rank = 0;
  bool first = true;
  for (const StoredRow& row : rows) {
    if (first || row.lineage != lineage) {
      lineage = row.lineage;
      rank = row.lineage == committing ? 1 : 0;  // the incoming iteration is the committing lineage's latest
      first = false;
    }
    total += row.bytes;
    if (!always_kept(r, row.iteration, rank++)) others.push_back(&row);
  }
  std::vector<std::pair<std::int64_t, std::uint32_t>> out;
  if (r.max_bytes == 0) return out;
  // Oldest first.
  std::sort(others.begin(), others.end(), [](const StoredRow* a, const StoredRow* b) {
    return std::tie(a->committed_at, a->lineage, a->iteration) < std::tie(b->committed_at, b->lineage, b->iteration);
  });
  for (const StoredRow* row : others) {
    if (total <= r.max_bytes) break;
    out.emplace_back(row->lineage, row->iteration);
    total -= row->bytes;
  }
  return out;
}

std::size_t ProfileStore::prune(std::int64_t lineage_id, std::uint64_t incoming) {
  std::vector<StoredRow> rows;
  {
    Statement q(db_,
                "SELECT lineage_id, iteration, length(data), committed_at FROM iteration"
                " ORDER BY lineage_id, iteration DESC");
    while (q.step())
      rows.push_back({q.integer(0), static_cast<std::uint32_t>(q.integer(1)), static_cast<std::uint64_t>(q.integer(2)),
                      q.text(3)});
  }
  const auto deletes = retention_deletes(rows, *retention_, lineage_id, incoming);
  for (const auto& [lineage, iteration] : deletes) {
    Statement del(db_, "DELETE FROM iteration WHERE lineage_id = ? AND iteration = ?");
    del.bind(1, lineage).bind(2, iteration);
    del.step();
  }
  return deletes.size();
}

void ProfileStore::limit_size(std::uint64_t bytes) {
  Statement ps(db_, "PRAGMA page_size");
  ps.step();
  const std::int64_t page = ps.integer(0);
  const std::string sql =
      "PRAGMA max_page_count = " + std::to_string(std::max<std::int64_t>(1, static_cast<std::int64_t>(bytes) / page));
  Statement q(db_, sql.c_str());
  q.step();
}

}  // namespace pam::store
