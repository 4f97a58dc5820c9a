// RAII owners for sqlite3 connections and prepared statements, and small
// helpers that turn SQLite return codes into ercs::Status.
//
// A Statement is reset (and its bindings cleared) when a Use() scope ends, so
// a cached statement can never be left half-stepped with a read lock held.
// Not thread-safe: a connection and its statements belong to one thread.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"

namespace ercs::sqlite {

struct ConnectionCloser {
  void operator()(sqlite3* db) const { sqlite3_close_v2(db); }
};
using Connection = std::unique_ptr<sqlite3, ConnectionCloser>;

struct StatementFinalizer {
  void operator()(sqlite3_stmt* stmt) const { sqlite3_finalize(stmt); }
};
using StatementPtr = std::unique_ptr<sqlite3_stmt, StatementFinalizer>;

// The Status code for an SQLite result code: a full disk or a failed read is
// an I/O error, a locked database busy, a damaged file corruption; anything
// else (a constraint, misuse) is a bug of ours.
inline StatusCode CodeOf(int rc) {
  switch (rc & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED: return StatusCode::kBusy;
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB: return StatusCode::kCorruption;
    case SQLITE_FULL:
    case SQLITE_IOERR:
    case SQLITE_CANTOPEN:
    case SQLITE_READONLY:
    case SQLITE_PERM:
    case SQLITE_NOLFS: return StatusCode::kIOError;
    default: return StatusCode::kInternal;
  }
}

// "<what>: <sqlite3_errmsg>", the one shape of every SQLite error we report.
inline Status Error(sqlite3* db, std::string_view what) {
  return Status::FromCode(CodeOf(sqlite3_extended_errcode(db)), std::string(what) + ": " + sqlite3_errmsg(db));
}

// Runs one or more SQL statements that return no rows.
inline Status Exec(sqlite3* db, const std::string& sql, std::string_view what) {
  char* message = nullptr;
  int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message);
  if (rc != SQLITE_OK) {
    std::string text = message ? message : sqlite3_errstr(rc);
    sqlite3_free(message);
    return Status::FromCode(CodeOf(rc), std::string(what) + ": " + text);
  }
  return OkStatus();
}

// A borrowed, bound view of a cached statement; resets it on destruction.
class Binder {
 public:
  explicit Binder(sqlite3_stmt* stmt) : stmt_(stmt) {}
  ~Binder() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  Binder(const Binder&) = delete;
  Binder& operator=(const Binder&) = delete;

  // Bind by 1-based position; the strings and blobs are copied by SQLite.
  Binder& Bind(int i, int64_t v) { Check(sqlite3_bind_int64(stmt_, i, v)); return *this; }
  Binder& Bind(int i, int v) { return Bind(i, static_cast<int64_t>(v)); }
  Binder& Bind(int i, double v) { Check(sqlite3_bind_double(stmt_, i, v)); return *this; }
  Binder& Bind(int i, std::string_view v) {
    Check(sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Binder& BindNull(int i) { Check(sqlite3_bind_null(stmt_, i)); return *this; }
  Binder& BindBlob(int i, const std::vector<unsigned char>& v) {
    // A zero-length blob is still a blob, not NULL.
    Check(sqlite3_bind_blob(stmt_, i, v.empty() ? "" : static_cast<const void*>(v.data()),
                            static_cast<int>(v.size()), SQLITE_TRANSIENT));
    return *this;
  }

  // SQLITE_ROW, SQLITE_DONE or an error code (the first bind error wins).
  int Step() { return bind_rc_ != SQLITE_OK ? bind_rc_ : sqlite3_step(stmt_); }

  int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double Real(int col) const { return sqlite3_column_double(stmt_, col); }
  bool IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::string Text(int col) const {
    const unsigned char* p = sqlite3_column_text(stmt_, col);
    return p ? std::string(reinterpret_cast<const char*>(p),
                           static_cast<size_t>(sqlite3_column_bytes(stmt_, col)))
             : std::string();
  }
  std::vector<unsigned char> Blob(int col) const {
    const auto* p = static_cast<const unsigned char*>(sqlite3_column_blob(stmt_, col));
    int n = sqlite3_column_bytes(stmt_, col);
    return p ? std::vector<unsigned char>(p, p + n) : std::vector<unsigned char>();
  }

 private:
  void Check(int rc) {
    if (rc != SQLITE_OK && bind_rc_ == SQLITE_OK) bind_rc_ = rc;
  }
  sqlite3_stmt* stmt_;
  int bind_rc_ = SQLITE_OK;
};

}  // namespace ercs::sqlite
