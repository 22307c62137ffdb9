// ProfileStore's damage handling: the latest good iteration (quarantining the damaged ones above
// it, at most kMaxQuarantinedInOneOpen), restore, the quarantine list, the encodings check, verify.
#include <sqlite3.h>

#include "store/profile_store.hpp"
#include "store/sqlite_statement.hpp"

namespace pam::store {

using sql::from_db;
using sql::Statement;
using sql::to_db;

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

}  // namespace pam::store
