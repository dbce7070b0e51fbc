// A small RAII wrapper over sqlite3 and sqlite3_stmt for the gallery store. Every failure throws
// Error(kIo) with SQLite's message, the database file and the statement. A Database, and every
// Statement prepared on it, is used from one thread at a time (connections open NOMUTEX).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

struct sqlite3;
struct sqlite3_stmt;

namespace mpuface::sqlite {

class Statement;

class Database {
 public:
  // Opens read-write; create = true also creates a missing file. busy_timeout in ms.
  Database(const std::filesystem::path& path, bool create, int busy_timeout_ms = 10000);
  ~Database();
  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  void exec(const std::string& sql) const;  // one or more statements, no results
  Statement prepare(const std::string& sql) const;
  std::int64_t last_insert_rowid() const;
  std::int64_t changes() const;  // rows changed by the last statement
  bool has_table(const std::string& name) const;
  // False where the file is not an SQLite database at all (SQLITE_NOTADB); throws otherwise.
  bool is_database() const;

  // Throws Error(kIo) "file: what (SQLite code N) in: sql".
  [[noreturn]] void fail(int rc, const std::string& sql) const;
  const std::string& file() const { return file_; }
  sqlite3* handle() const { return db_; }

 private:
  sqlite3* db_ = nullptr;
  std::string file_;
};

class Statement {
 public:
  Statement(const Database& db, const std::string& sql);
  ~Statement();
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&&) = delete;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Parameters are 1-based, as in SQLite.
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, const std::string& text);
  Statement& bind_real(int index, double value);
  Statement& bind_blob(int index, std::string_view bytes);

  bool step();  // true: a row is ready; false: done
  void run();   // steps to the end, expecting no rows
  void reset();

  // Columns are 0-based.
  bool is_null(int column) const;
  std::int64_t integer(int column) const;
  double real(int column) const;
  std::string text(int column) const;
  std::string_view blob(int column) const;  // valid until the next step/reset

 private:
  const Database* db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string sql_;
};

// Copies every page of `from` into `to` with SQLite's online backup (sqlite3_backup_*): `from`
// is read as one consistent snapshot while other connections go on writing to it (WAL), and
// `to` is replaced in one step under its write lock. Error(kIo) naming both files on failure.
void copy_database(const Database& from, const Database& to);

// BEGIN IMMEDIATE on construction; ROLLBACK on destruction unless commit() ran.
class Transaction {
 public:
  explicit Transaction(const Database& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  const Database& db_;
  bool done_ = false;
};

}  // namespace mpuface::sqlite
