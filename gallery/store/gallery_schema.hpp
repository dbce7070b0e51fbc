// The gallery's SQLite schema and its versions (meta.schema_version):
//   1  subjects, templates (blob, checksum, source name), scans (the registered points);
//   2  each template also keeps its scan's acquisition quality (mpuface/quality.hpp), in columns
//      of `templates` that are NULL for templates enrolled before;
//   3  and the hash of its source scan's bytes (`source_hash`, NULL for templates enrolled
//      before: the blob's meta has it), indexed with the subject, so that enrolling is re-runnable;
//   4  the score normalisation's cohort (a probe a member subject) and each template's statistics
//      against it (identify/score_norm.hpp), both removed with their subject or template.
// A new gallery is created at version 1 and migrated at once, so that every gallery goes through
// the same steps. An older gallery is migrated when it is opened, after a copy of the file as it
// was (GalleryStore::open: G.db.schemaN.bak, for the mpuface that wrote it); where that cannot
// be written (a read-only file) it is read as it is (its templates have no quality, ...) and
// migrated by its first enrollment, in that enrollment's transaction.
#pragma once

#include <optional>
#include <string>

#include "mpuface/quality.hpp"
#include "store/sqlite_db.hpp"

namespace mpuface::gallery_schema {

// Creates the tables in an empty database (create = true) and checks that the file is an
// mpuface gallery this version can read: Error(kUsage) naming the file otherwise.
void open(const sqlite::Database& db, bool create);

// The file's schema version, read now (another connection may have migrated it).
int version(const sqlite::Database& db);

// A `meta` row's value ("" when absent), and writing one (inside the caller's transaction).
std::string meta_value(const sqlite::Database& db, const std::string& key);
void set_meta_value(const sqlite::Database& db, const std::string& key, const std::string& value);
// A stored real: "" (absent) reads as 0; anything else that is not a number is damage
// (Error(kParse) naming the file and the key). real_text: the shortest text that reads back.
double meta_real(const sqlite::Database& db, const std::string& key);
std::string real_text(double v);

// Brings the schema to kGallerySchemaVersion; nothing when it is there. Runs inside the caller's
// write transaction (BEGIN IMMEDIATE), so that concurrent writers migrate once.
void migrate(const sqlite::Database& db);

// The quality columns of `templates` for a SELECT over `templates t` (kQualityColumnCount of
// them): the columns at `schema` >= 2, NULLs before.
inline constexpr int kQualityColumnCount = 10;
std::string quality_select(int schema);
// The same names for an INSERT's column list, and their values bound from parameter `first` on.
std::string quality_insert_columns();
void bind_quality(sqlite::Statement& st, int first, const AcquisitionQuality& q);
// Read from column `first` on; nullopt for a template without quality (NULL method).
std::optional<AcquisitionQuality> read_quality(const sqlite::Statement& st, int first);

}  // namespace mpuface::gallery_schema
