// The SQLite helpers of ProfileStore's files (profile_store*.cpp): a prepared statement, the
// disk-full error, checksums as SQLite's signed integers. Internal to pam_store.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <cstring>
#include <string>

#include "store/profile_store.hpp"

namespace pam::store::sql {

[[noreturn]] inline void throw_full(sqlite3* db) {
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
inline std::int64_t to_db(std::uint64_t v) {
  std::int64_t s;
  std::memcpy(&s, &v, sizeof s);
  return s;
}
inline std::uint64_t from_db(std::int64_t v) {
  std::uint64_t u;
  std::memcpy(&u, &v, sizeof u);
  return u;
}
}  // namespace pam::store::sql
