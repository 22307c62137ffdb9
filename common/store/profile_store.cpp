// ProfileStore: the schema, lineages, commits, loads, export. Its damage handling (quarantine,
// restore, verify) is in profile_store_damage.cpp, its retention (pruning, the checkpointer) in
// profile_store_retention.cpp; the SQLite helpers they share in sqlite_statement.hpp.
#include "store/profile_store.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <tuple>

#include "store/profile_codec.hpp"
#include "store/sqlite_statement.hpp"

namespace pam::store {

using sql::from_db;
using sql::Statement;
using sql::throw_full;
using sql::to_db;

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
