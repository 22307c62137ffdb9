// (Over 15 KB: one class over one SQLite schema - lineages, iterations, quarantine - whose
// statements and transactions read best side by side.)
#include "store/profile_store.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <tuple>

#include "store/profile_codec.hpp"

namespace pam::store {

namespace {

[[noreturn]] void throw_full(sqlite3* db) {
  const char* file = sqlite3_db_filename(db, "main");
  throw StoreFull(std::string("store: the disk holding ") + (file ? file : "the database") + " is full (SQLite: " +
                  sqlite3_errmsg(db) + "); nothing more can be committed: free space, then start pam-memory again");
}

// RAII for one prepared statement.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK)
      throw StoreError(std::string("store: cannot prepare '") + sql + "': " + sqlite3_errmsg(db));
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement& bind(int i, std::int64_t v) {
    check(sqlite3_bind_int64(stmt_, i, v));
    return *this;
  }
  Statement& bind(int i, const std::string& v) {
    check(sqlite3_bind_text(stmt_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Statement& bind_blob(int i, const void* data, std::size_t bytes) {
    check(sqlite3_bind_blob64(stmt_, i, data, bytes, SQLITE_STATIC));
    return *this;
  }
  // True while there is a row.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    if (rc == SQLITE_FULL) throw_full(db_);
    throw StoreError(std::string("store: ") + sqlite3_errmsg(db_));
  }
  std::int64_t integer(int col) { return sqlite3_column_int64(stmt_, col); }
  std::string text(int col) {
    const unsigned char* t = sqlite3_column_text(stmt_, col);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  const void* blob(int col, std::size_t& bytes) {
    const void* p = sqlite3_column_blob(stmt_, col);
    bytes = static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col));
    return p;
  }

 private:
  void check(int rc) {
    if (rc != SQLITE_OK) throw StoreError(std::string("store: bind failed: ") + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

// The checksum travels as a signed 64-bit integer in SQLite; the bits are the same.
std::int64_t to_db(std::uint64_t v) {
  std::int64_t s;
  std::memcpy(&s, &v, sizeof s);
  return s;
}
std::uint64_t from_db(std::int64_t v) {
  std::uint64_t u;
  std::memcpy(&u, &v, sizeof u);
  return u;
}

}  // namespace

ProfileStore::ProfileStore(const std::string& path, Open mode) : path_(path) {
  if (mode == Open::MustExist && (path.empty() || !std::ifstream(path).good()))
    throw StoreError("store: no database at " + path + " (pam-memory creates it when it runs; check the path)");
  const int flags =
      SQLITE_OPEN_READWRITE | SQLITE_OPEN_FULLMUTEX | (mode == Open::CreateIfMissing ? SQLITE_OPEN_CREATE : 0);
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw StoreError("store: cannot open " + path + ": " + msg);
  }
  sqlite3_busy_timeout(db_, 5000);
  try {
    // A new file only (an existing one: set_retention switches the vacuum). Not on an existing
    // file: setting auto_vacuum writes its header even when unchanged, which on a full disk made
    // the read-only tools fail to open it. 64 KiB pages: an iteration is a chain of overflow
    // pages, written and read a page at a time, so the largest page makes 16 times fewer of them
    // than the default 4 KiB (tests/README.md, "The store").
    bool fresh = false;
    {
      Statement q(db_, "SELECT COUNT(*) FROM sqlite_master");
      q.step();
      fresh = q.integer(0) == 0;
    }
    if (fresh) {
      exec("PRAGMA page_size=65536");
      exec("PRAGMA auto_vacuum=INCREMENTAL");
    }
    // Debian's SQLite zeroes every deleted page (secure_delete on), which doubles what a commit
    // that prunes an iteration writes; FAST zeroes only what costs no extra I/O.
    exec("PRAGMA secure_delete=FAST");
    exec("PRAGMA journal_mode=WAL");
    exec("PRAGMA synchronous=FULL");
    exec("PRAGMA foreign_keys=ON");
    exec(
        "CREATE TABLE IF NOT EXISTS lineage ("
        " id INTEGER PRIMARY KEY,"
        " rig TEXT NOT NULL, law TEXT NOT NULL, config_hash TEXT NOT NULL,"
        " width INTEGER NOT NULL, samples INTEGER NOT NULL, created_at TEXT NOT NULL,"
        " UNIQUE (rig, law, config_hash))");
    exec(
        "CREATE TABLE IF NOT EXISTS iteration ("
        " lineage_id INTEGER NOT NULL REFERENCES lineage(id) ON DELETE CASCADE,"
        " iteration INTEGER NOT NULL, checksum INTEGER NOT NULL, committed_at TEXT NOT NULL,"
        " data BLOB NOT NULL, PRIMARY KEY (lineage_id, iteration))");
    // Iterations found damaged: out of their lineage, kept for inspection.
    exec(
        "CREATE TABLE IF NOT EXISTS quarantine ("
        " lineage_id INTEGER NOT NULL REFERENCES lineage(id) ON DELETE CASCADE,"
        " iteration INTEGER NOT NULL, checksum INTEGER NOT NULL, committed_at TEXT NOT NULL,"
        " data BLOB NOT NULL, reason TEXT NOT NULL, quarantined_at TEXT NOT NULL)");
    // How `data` is stored: 0 = the raw doubles (databases of releases before 2026-12-17, read as
    // they are), 1 = the profile codec (store/profile_codec.hpp). Added to an older database here.
    for (const char* table : {"iteration", "quarantine"}) {
      Statement has(
          db_,
          (std::string("SELECT COUNT(*) FROM pragma_table_info('") + table + "') WHERE name = 'encoding'").c_str());
      has.step();
      if (has.integer(0) == 0)
        exec((std::string("ALTER TABLE ") + table + " ADD COLUMN encoding INTEGER NOT NULL DEFAULT 0").c_str());
    }
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

ProfileStore::~ProfileStore() {
  if (checkpointer_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_one();
    checkpointer_.join();
  }
  if (checkpoint_db_) sqlite3_close(checkpoint_db_);
  if (db_) sqlite3_close(db_);
}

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

void ProfileStore::exec(const char* sql) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, &err);
  if (rc == SQLITE_FULL) {
    sqlite3_free(err);
    throw_full(db_);
  }
  if (rc != SQLITE_OK) {
    const std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw StoreError("store: " + path_ + ": " + msg + " (in '" + sql + "')");
  }
}

std::optional<Lineage> ProfileStore::find_lineage(const LineageKey& key) {
  Statement q(db_, "SELECT id FROM lineage WHERE rig = ? AND law = ? AND config_hash = ?");
  q.bind(1, key.rig).bind(2, key.law).bind(3, key.config_hash);
  if (!q.step()) return std::nullopt;
  return lineage_by_id(q.integer(0));
}

std::optional<Lineage> ProfileStore::lineage_by_id(std::int64_t id) {
  Statement q(db_,
              "SELECT l.rig, l.law, l.config_hash, l.width, l.samples, l.created_at,"
              " (SELECT COUNT(*) FROM iteration i WHERE i.lineage_id = l.id),"
              " (SELECT COALESCE(MAX(iteration), 0) FROM iteration i WHERE i.lineage_id = l.id)"
              " FROM lineage l WHERE l.id = ?");
  q.bind(1, id);
  if (!q.step()) return std::nullopt;
  Lineage l;
  l.id = id;
  l.key = {q.text(0), q.text(1), q.text(2)};
  l.width = static_cast<std::uint32_t>(q.integer(3));
  l.samples = static_cast<std::uint64_t>(q.integer(4));
  l.created_at = q.text(5);
  l.iterations = static_cast<std::uint32_t>(q.integer(6));
  l.latest_iteration = static_cast<std::uint32_t>(q.integer(7));
  return l;
}

Lineage ProfileStore::open_lineage(const LineageKey& key, std::uint32_t width, std::uint64_t samples) {
  if (key.rig.empty() || key.law.empty() || key.config_hash.empty())
    throw StoreError("store: a lineage needs a rig, a law and a configuration hash");
  if (width == 0 || samples == 0) throw StoreError("store: a lineage needs a width and a sample count > 0");
  if (samples > kMaxProfileDoubles / width)
    throw StoreError("store: a lineage of " + std::to_string(samples) + " samples x " + std::to_string(width) +
                     " values is beyond the store's limit of " + std::to_string(kMaxProfileDoubles) + " values");
  if (auto existing = find_lineage(key)) {
    if (existing->width != width || existing->samples != samples)
      throw StoreError("store: lineage " + key.rig + "/" + key.law + "/" + key.config_hash + " holds profiles of " +
                       std::to_string(existing->samples) + " x " + std::to_string(existing->width) + ", refusing " +
                       std::to_string(samples) + " x " + std::to_string(width));
    return *existing;
  }
  // OR IGNORE: another process may have created it since the look-up above.
  Statement ins(db_,
                "INSERT OR IGNORE INTO lineage (rig, law, config_hash, width, samples, created_at)"
                " VALUES (?, ?, ?, ?, ?, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))");
  ins.bind(1, key.rig)
      .bind(2, key.law)
      .bind(3, key.config_hash)
      .bind(4, width)
      .bind(5, static_cast<std::int64_t>(samples));
  ins.step();
  const auto created = find_lineage(key);
  if (!created || created->width != width || created->samples != samples)
    throw StoreError("store: lineage " + key.rig + "/" + key.law + "/" + key.config_hash +
                     " was created with another shape by another process");
  return *created;
}

void ProfileStore::rekey_lineage(std::int64_t id, const std::string& config_hash) {
  if (config_hash.empty()) throw StoreError("store: a lineage needs a configuration hash");
  const auto l = lineage_by_id(id);
  if (!l) throw StoreError("store: no lineage " + std::to_string(id));
  if (find_lineage({l->key.rig, l->key.law, config_hash}))
    throw StoreError("store: lineage " + l->key.rig + "/" + l->key.law + "/" + config_hash + " exists already");
  Statement up(db_, "UPDATE lineage SET config_hash = ? WHERE id = ?");
  up.bind(1, config_hash).bind(2, id);
  up.step();
}

void ProfileStore::relabel_lineage(std::int64_t id, const LineageKey& key) {
  if (key.rig.empty() || key.law.empty() || key.config_hash.empty())
    throw StoreError("store: a lineage key needs a rig, a law and a configuration hash");
  if (!lineage_by_id(id)) throw StoreError("store: no lineage " + std::to_string(id));
  if (find_lineage(key))
    throw StoreError("store: lineage " + key.rig + "/" + key.law + "/" + key.config_hash + " exists already");
  Statement up(db_, "UPDATE lineage SET rig = ?, law = ?, config_hash = ? WHERE id = ?");
  up.bind(1, key.rig).bind(2, key.law).bind(3, key.config_hash).bind(4, id);
  up.step();
}

std::vector<Lineage> ProfileStore::lineages() {
  std::vector<std::int64_t> ids;
  {
    Statement q(db_, "SELECT id FROM lineage ORDER BY id");
    while (q.step()) ids.push_back(q.integer(0));
  }
  std::vector<Lineage> out;
  for (auto id : ids) out.push_back(*lineage_by_id(id));
  return out;
}

bool ProfileStore::commit(std::int64_t lineage_id, std::uint32_t iteration, const std::vector<double>& data) {
  return commit_checked(lineage_id, iteration, data, std::nullopt, std::nullopt);
}

bool ProfileStore::commit(std::int64_t lineage_id, std::uint32_t iteration, const std::vector<double>& data,
                          std::uint64_t expected_checksum, std::optional<std::uint64_t> computed) {
  return commit_checked(lineage_id, iteration, data, expected_checksum, computed);
}

bool ProfileStore::commit_checked(std::int64_t lineage_id, std::uint32_t iteration, const std::vector<double>& data,
                                  std::optional<std::uint64_t> expected, std::optional<std::uint64_t> computed) {
  const auto l = lineage_by_id(lineage_id);
  if (!l) throw StoreError("store: no lineage " + std::to_string(lineage_id));
  if (data.size() != l->samples * l->width)
    throw StoreError("store: iteration " + std::to_string(iteration) + " has " + std::to_string(data.size()) +
                     " values, lineage expects " + std::to_string(l->samples * l->width));
  for (std::size_t i = 0; i < data.size(); ++i)
    if (!std::isfinite(data[i]))
      throw StoreError("store: iteration " + std::to_string(iteration) + " has a non-finite value at sample " +
                       std::to_string(i / l->width) + "; not committed");
  const std::uint64_t sum = computed ? *computed : profile_checksum(data.data(), data.size());
  if (expected && *expected != sum)
    throw ChecksumMismatch("store: iteration " + std::to_string(iteration) +
                           " does not match the checksum it was sent with; not committed");
  exec("BEGIN IMMEDIATE");
  try {
    std::uint32_t latest = 0;
    {
      Statement q(db_, "SELECT COALESCE(MAX(iteration), 0) FROM iteration WHERE lineage_id = ?");
      q.bind(1, lineage_id);
      q.step();
      latest = static_cast<std::uint32_t>(q.integer(0));
    }
    if (iteration <= latest) {
      Statement q(db_, "SELECT checksum FROM iteration WHERE lineage_id = ? AND iteration = ?");
      q.bind(1, lineage_id).bind(2, iteration);
      const bool same = q.step() && from_db(q.integer(0)) == sum;
      exec("ROLLBACK");
      if (same) return false;
      throw StoreError("store: iteration " + std::to_string(iteration) +
                       " is already committed with another profile (latest is " + std::to_string(latest) + ")");
    }
    if (iteration != latest + 1) {
      exec("ROLLBACK");
      throw StoreError("store: iteration " + std::to_string(iteration) + " does not follow the latest committed (" +
                       std::to_string(latest) + ")");
    }
    const std::vector<std::uint8_t>* encoded = nullptr;
    try {
      encoded = &encoder_.encode(data.data(), data.size(), l->width);
    } catch (const CodecError& e) {
      throw StoreError("store: iteration " + std::to_string(iteration) + " cannot be encoded: " + e.what());
    }
    // The ones retention no longer keeps go first, so the new one reuses their pages.
    const std::size_t pruned = retention_ ? prune(lineage_id, encoded->size()) : 0;
    Statement ins(db_,
                  "INSERT INTO iteration (lineage_id, iteration, checksum, committed_at, data, encoding)"
                  " VALUES (?, ?, ?, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), ?, 1)");
    ins.bind(1, lineage_id).bind(2, iteration).bind(3, to_db(sum));
    ins.bind_blob(4, encoded->data(), encoded->size());
    ins.step();
    exec("COMMIT");
    if (retention_) {
      if (pruned > 0) exec("PRAGMA incremental_vacuum");
      // The WAL holds the whole iteration until a checkpoint: written into the file and truncated
      // by the checkpointer, so memory.sqlite-wal does not stay at the size of the largest commit.
      {
        std::lock_guard<std::mutex> lock(mutex_);
        checkpoint_pending_ = true;
      }
      wake_.notify_one();
    }
    return true;
  } catch (const StoreError&) {
    if (!sqlite3_get_autocommit(db_)) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::optional<StoredIteration> ProfileStore::load(std::int64_t lineage_id, std::uint32_t iteration) {
  Statement q(db_,
              "SELECT checksum, committed_at, data, encoding FROM iteration WHERE lineage_id = ? AND iteration = ?");
  q.bind(1, lineage_id).bind(2, iteration);
  if (!q.step()) return std::nullopt;
  StoredIteration s;
  s.iteration = iteration;
  s.checksum = from_db(q.integer(0));
  s.committed_at = q.text(1);
  std::size_t bytes = 0;
  const void* p = q.blob(2, bytes);
  const std::string which =
      "store: iteration " + std::to_string(iteration) + " of lineage " + std::to_string(lineage_id);
  // The lineage's shape is what the bytes must hold: checked before anything is allocated for them.
  const auto l = lineage_by_id(lineage_id);
  if (!l) throw StoreError("store: no lineage " + std::to_string(lineage_id));
  if (l->width == 0 || l->samples == 0 || l->samples > kMaxProfileDoubles / l->width)
    throw StoreError("store: lineage " + std::to_string(lineage_id) + " declares " + std::to_string(l->samples) +
                     " samples of width " + std::to_string(l->width) + ": its row in the database is damaged");
  const std::uint64_t expected = l->samples * l->width;
  if (q.integer(3) == 1) {
    try {
      s.data = decode_profile(static_cast<const std::uint8_t*>(p), bytes, expected);
    } catch (const CodecError& e) {
      throw DamagedIteration(which + " fails its checksum (it does not even decode: " + e.what() +
                             "): the database file is damaged");
    }
  } else if (q.integer(3) == 0) {
    if (bytes != expected * sizeof(double))
      throw DamagedIteration(which + " holds " + std::to_string(bytes) + " bytes, its lineage's " +
                             std::to_string(l->samples) + " x " + std::to_string(l->width) + " doubles are " +
                             std::to_string(expected * sizeof(double)) + ": the database file is damaged");
    s.data.resize(bytes / sizeof(double));
    if (bytes) std::memcpy(s.data.data(), p, bytes);
  } else {
    throw NewerEncoding(which + " is in encoding " + std::to_string(q.integer(3)) +
                        ", which this release does not know (it reads 0 and 1): it was written by a newer "
                        "release of pam-ilc; run that release again (nothing was changed in the file)");
  }
  if (profile_checksum(s.data.data(), s.data.size()) != s.checksum)
    throw DamagedIteration("store: iteration " + std::to_string(iteration) + " of lineage " +
                           std::to_string(lineage_id) + " fails its checksum: the database file is damaged");
  return s;
}

std::optional<StoredIteration> ProfileStore::latest(std::int64_t lineage_id) {
  const auto l = lineage_by_id(lineage_id);
  if (!l || l->latest_iteration == 0) return std::nullopt;
  return load(lineage_id, l->latest_iteration);
}

std::optional<StoredIteration> ProfileStore::latest_good(std::int64_t lineage_id,
                                                         std::vector<QuarantinedIteration>* quarantined) {
  for (int moved = 0;; ++moved) {
    const auto l = lineage_by_id(lineage_id);
    if (!l || l->latest_iteration == 0) return std::nullopt;
    try {
      return load(lineage_id, l->latest_iteration);
    } catch (const DamagedIteration& e) {
      if (moved == kMaxQuarantinedInOneOpen)
        throw StoreError("store: lineage " + std::to_string(lineage_id) + ": " + std::to_string(moved + 1) +
                         " damaged iterations in a row (the latest: " + e.what() + "); " + std::to_string(moved) +
                         " were quarantined and no more are moved in one open, so that a damaged file does not "
                         "empty the lineage: check the disk, `pam-memory verify`, then `pam-memory restore` "
                         "or restore the file from a backup");
      quarantine(lineage_id, l->latest_iteration, e.what());
      if (quarantined) quarantined->push_back({lineage_id, l->latest_iteration, e.what(), ""});
    }
  }
}

std::uint64_t ProfileStore::restore(std::int64_t lineage_id, std::uint32_t iteration) {
  const auto l = lineage_by_id(lineage_id);
  if (!l) throw StoreError("store: no lineage " + std::to_string(lineage_id));
  if (iteration <= l->latest_iteration)
    throw StoreError("store: lineage " + std::to_string(lineage_id) + " went on to iteration " +
                     std::to_string(l->latest_iteration) + " after iteration " + std::to_string(iteration) +
                     " was quarantined; only an iteration above the latest can be put back (delete the later ones "
                     "first, or export the quarantined bytes)");
  if (iteration > l->latest_iteration + 1)
    throw StoreError("store: lineage " + std::to_string(lineage_id) + " is at iteration " +
                     std::to_string(l->latest_iteration) + ": iteration " + std::to_string(iteration) +
                     " was learned from the ones between; restore iteration " +
                     std::to_string(l->latest_iteration + 1) + " first");
  exec("BEGIN IMMEDIATE");
  try {
    Statement mv(db_,
                 "INSERT INTO iteration (lineage_id, iteration, checksum, committed_at, data, encoding)"
                 " SELECT lineage_id, iteration, checksum, committed_at, data, encoding FROM quarantine"
                 " WHERE lineage_id = ? AND iteration = ? ORDER BY quarantined_at DESC LIMIT 1");
    mv.bind(1, lineage_id).bind(2, iteration);
    mv.step();
    if (sqlite3_changes(db_) == 0)
      throw StoreError("store: lineage " + std::to_string(lineage_id) + " has no quarantined iteration " +
                       std::to_string(iteration) + " (pam-memory list --lineage " + std::to_string(lineage_id) +
                       " shows them)");
    const auto back = load(lineage_id, iteration);  // the checksum, the shape: still damaged is refused
    Statement del(db_, "DELETE FROM quarantine WHERE lineage_id = ? AND iteration = ?");
    del.bind(1, lineage_id).bind(2, iteration);
    del.step();
    exec("COMMIT");
    return back->checksum;
  } catch (const StoreError&) {
    if (!sqlite3_get_autocommit(db_)) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

void ProfileStore::quarantine(std::int64_t lineage_id, std::uint32_t iteration, const std::string& reason) {
  exec("BEGIN IMMEDIATE");
  try {
    Statement mv(
        db_,
        "INSERT INTO quarantine (lineage_id, iteration, checksum, committed_at, data, encoding, reason, quarantined_at)"
        " SELECT lineage_id, iteration, checksum, committed_at, data, encoding, ?, strftime('%Y-%m-%dT%H:%M:%fZ', "
        "'now')"
        " FROM iteration WHERE lineage_id = ? AND iteration = ?");
    mv.bind(1, reason).bind(2, lineage_id).bind(3, iteration);
    mv.step();
    Statement del(db_, "DELETE FROM iteration WHERE lineage_id = ? AND iteration = ?");
    del.bind(1, lineage_id).bind(2, iteration);
    del.step();
    exec("COMMIT");
  } catch (const StoreError&) {
    if (!sqlite3_get_autocommit(db_)) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::vector<QuarantinedIteration> ProfileStore::quarantined(std::int64_t lineage_id) {
  Statement q(db_,
              "SELECT lineage_id, iteration, reason, quarantined_at FROM quarantine"
              " WHERE ? = 0 OR lineage_id = ? ORDER BY quarantined_at, lineage_id, iteration");
  q.bind(1, lineage_id).bind(2, lineage_id);
  std::vector<QuarantinedIteration> out;
  while (q.step()) out.push_back({q.integer(0), static_cast<std::uint32_t>(q.integer(1)), q.text(2), q.text(3)});
  return out;
}

void ProfileStore::check_encodings() {
  Statement q(db_, "SELECT lineage_id, iteration, encoding FROM iteration WHERE encoding NOT IN (0, 1) LIMIT 1");
  if (q.step())
    throw NewerEncoding("store: " + path_ + ": iteration " + std::to_string(q.integer(1)) + " of lineage " +
                        std::to_string(q.integer(0)) + " is in encoding " + std::to_string(q.integer(2)) +
                        ", which this release does not know (it reads 0 and 1): the file was written by a newer "
                        "release of pam-ilc; run that release (nothing was changed in the file)");
}

std::vector<QuarantinedIteration> ProfileStore::verify() {
  std::vector<std::pair<std::int64_t, std::uint32_t>> all;
  {
    Statement q(db_, "SELECT lineage_id, iteration FROM iteration ORDER BY lineage_id, iteration");
    while (q.step()) all.emplace_back(q.integer(0), static_cast<std::uint32_t>(q.integer(1)));
  }
  std::vector<QuarantinedIteration> damaged;
  for (const auto& [lineage, iteration] : all) {
    try {
      load(lineage, iteration);
    } catch (const DamagedIteration& e) {
      damaged.push_back({lineage, iteration, e.what(), ""});
    }
  }
  return damaged;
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

std::size_t ProfileStore::prune(std::int64_t lineage_id, std::uint64_t incoming) {
  struct Row {
    std::int64_t lineage;
    std::uint32_t iteration;
    std::uint64_t bytes;
    std::string committed_at;
  };
  std::vector<Row> others;  // not kept whatever the size
  std::uint64_t total = incoming;
  {
    Statement q(db_,
                "SELECT lineage_id, iteration, length(data), committed_at FROM iteration"
                " ORDER BY lineage_id, iteration DESC");
    std::int64_t lineage = 0;
    std::size_t rank = 0;
    while (q.step()) {
      Row r{q.integer(0), static_cast<std::uint32_t>(q.integer(1)), static_cast<std::uint64_t>(q.integer(2)),
            q.text(3)};
      if (r.lineage != lineage) {
        lineage = r.lineage;
        rank = r.lineage == lineage_id ? 1 : 0;  // the incoming iteration is the committing lineage's latest
      }
      total += r.bytes;
      if (!always_kept(*retention_, r.iteration, rank++)) others.push_back(std::move(r));
    }
  }
  if (retention_->max_bytes == 0) return 0;
  // Oldest first.
  std::sort(others.begin(), others.end(), [](const Row& a, const Row& b) {
    return std::tie(a.committed_at, a.lineage, a.iteration) < std::tie(b.committed_at, b.lineage, b.iteration);
  });
  std::size_t deleted = 0;
  for (const Row& r : others) {
    if (total <= retention_->max_bytes) break;
    Statement del(db_, "DELETE FROM iteration WHERE lineage_id = ? AND iteration = ?");
    del.bind(1, r.lineage).bind(2, r.iteration);
    del.step();
    total -= r.bytes;
    ++deleted;
  }
  return deleted;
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

std::vector<IterationInfo> ProfileStore::iterations(std::int64_t lineage_id) {
  Statement q(db_,
              "SELECT iteration, checksum, length(data), committed_at FROM iteration WHERE lineage_id = ?"
              " ORDER BY iteration");
  q.bind(1, lineage_id);
  std::vector<IterationInfo> out;
  while (q.step())
    out.push_back({static_cast<std::uint32_t>(q.integer(0)), from_db(q.integer(1)),
                   static_cast<std::uint64_t>(q.integer(2)), q.text(3)});
  return out;
}

bool ProfileStore::delete_lineage(std::int64_t lineage_id) {
  Statement del(db_, "DELETE FROM lineage WHERE id = ?");
  del.bind(1, lineage_id);
  del.step();
  return sqlite3_changes(db_) > 0;
}

void ProfileStore::export_csv(std::int64_t lineage_id, std::uint32_t iteration, const std::string& path,
                              const std::vector<std::string>& columns) {
  const auto l = lineage_by_id(lineage_id);
  if (!l) throw StoreError("store: no lineage " + std::to_string(lineage_id));
  const auto it = load(lineage_id, iteration);
  if (!it)
    throw StoreError("store: lineage " + std::to_string(lineage_id) + " has no iteration " + std::to_string(iteration));
  std::ofstream out(path);
  if (!out) throw StoreError("store: cannot write " + path);
  out << "sample";
  const bool named = columns.size() == l->width;
  for (std::uint32_t c = 0; c < l->width; ++c) {
    if (named)
      out << "," << columns[c];
    else
      out << ",p" << c;
  }
  out << "\n";
  out.precision(17);
  for (std::uint64_t s = 0; s < l->samples; ++s) {
    out << s;
    for (std::uint32_t c = 0; c < l->width; ++c) out << "," << it->data[s * l->width + c];
    out << "\n";
  }
  if (!out.flush()) throw StoreError("store: cannot write " + path);
}

}  // namespace pam::store
