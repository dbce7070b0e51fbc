// The score normalisation's cohort in the gallery (schema 4, gallery_schema.hpp): the member
// probes, each template's statistics and the cohort's scale. A gallery of an older schema has
// none; the first write migrates it.
#include "mpuface/error.hpp"
#include "mpuface/scan_io.hpp"
#include "store/gallery_schema.hpp"
#include "store/gallery_store.hpp"
#include "store/gallery_store_impl.hpp"

namespace mpuface {

namespace {

bool has_cohort_tables(const sqlite::Database& db) {
  return gallery_schema::version(db) >= 4;
}

using gallery_schema::meta_real;
using gallery_schema::real_text;

void delete_cohort(const sqlite::Database& db) {
  db.exec("DELETE FROM cohort");
  db.exec("DELETE FROM template_norms");
  db.exec(
      "DELETE FROM meta WHERE key IN ('cohort_scale_mean', 'cohort_scale_sd', "
      "'cohort_matcher') OR substr(key, 1, 12) = 'calibration_'");  // thresholds measured on it
}

}  // namespace

void GalleryStore::set_cohort(const std::vector<CohortMember>& members,
                              const std::vector<std::pair<std::int64_t, CohortStats>>& norms,
                              const CohortScale& scale, const std::string& matcher) {
  const sqlite::Database& db = impl_->db;
  std::vector<std::string> plys;
  plys.reserve(members.size());
  for (const CohortMember& m : members) {
    validate_scan(m.probe, "cohort probe of '" + m.subject + "'");
    plys.push_back(format_scan(m.probe, ScanFormat::kPly));
  }
  sqlite::Transaction tx(db);
  gallery_schema::migrate(db);
  delete_cohort(db);
  auto add = db.prepare(
      "INSERT INTO cohort(subject_id, probe, checksum) "
      "SELECT id, ?2, ?3 FROM subjects WHERE label = ?1");
  for (std::size_t i = 0; i < members.size(); ++i) {
    add.bind(1, members[i].subject).bind_blob(2, plys[i]).bind(3, std::int64_t{crc32(plys[i])});
    add.run();
    if (db.changes() != 1) {
      throw Error(ErrorKind::kUsage, impl_->path.string() + ": cohort member '" +
                                         members[i].subject + "' is not an enrolled subject");
    }
    add.reset();
  }
  auto norm = db.prepare(
      "INSERT OR REPLACE INTO template_norms(template_id, mean, sd, members) "
      "VALUES (?1, ?2, ?3, ?4)");
  for (const auto& [id, stats] : norms) {
    norm.bind(1, id).bind_real(2, stats.mean).bind_real(3, stats.sd);
    norm.bind(4, static_cast<std::int64_t>(stats.members)).run();
    norm.reset();
  }
  gallery_schema::set_meta_value(db, "cohort_scale_mean", real_text(scale.mean));
  gallery_schema::set_meta_value(db, "cohort_scale_sd", real_text(scale.sd));
  gallery_schema::set_meta_value(db, "cohort_matcher", matcher);
  tx.commit();
}

void GalleryStore::clear_cohort() {
  const sqlite::Database& db = impl_->db;
  sqlite::Transaction tx(db);
  gallery_schema::migrate(db);
  delete_cohort(db);
  tx.commit();
}

std::vector<CohortMember> GalleryStore::load_cohort() const {
  const sqlite::Database& db = impl_->db;
  std::vector<CohortMember> out;
  if (!has_cohort_tables(db)) return out;
  auto st = db.prepare(
      "SELECT s.label, c.probe, c.checksum FROM cohort c JOIN subjects s ON s.id = c.subject_id "
      "ORDER BY c.subject_id");
  while (st.step()) {
    const std::string name = impl_->path.string() + ": cohort probe of '" + st.text(0) + "'";
    const std::string_view ply = st.blob(1);
    if (crc32(ply) != static_cast<std::uint32_t>(st.integer(2))) {
      throw_parse(name, "checksum mismatch");
    }
    out.push_back({st.text(0), parse_scan(ply, ScanFormat::kPly, name)});
  }
  return out;
}

CohortInfo GalleryStore::cohort_info() const {
  const sqlite::Database& db = impl_->db;
  CohortInfo info;
  if (!has_cohort_tables(db)) return info;
  auto members = db.prepare("SELECT count(*) FROM cohort");
  if (members.step()) info.members = static_cast<std::size_t>(members.integer(0));
  auto norms = db.prepare("SELECT count(*) FROM template_norms");
  if (norms.step()) info.normalised_templates = static_cast<std::size_t>(norms.integer(0));
  info.scale.mean = meta_real(db, "cohort_scale_mean");
  info.scale.sd = meta_real(db, "cohort_scale_sd");
  info.matcher = gallery_schema::meta_value(db, "cohort_matcher");
  return info;
}

std::vector<std::pair<std::int64_t, CohortStats>> GalleryStore::template_norms() const {
  const sqlite::Database& db = impl_->db;
  std::vector<std::pair<std::int64_t, CohortStats>> out;
  if (!has_cohort_tables(db)) return out;
  auto st = db.prepare("SELECT template_id, mean, sd, members FROM template_norms ORDER BY 1");
  while (st.step()) {
    CohortStats s;
    s.mean = st.real(1);
    s.sd = st.real(2);
    s.members = static_cast<std::size_t>(st.integer(3));
    out.emplace_back(st.integer(0), s);
  }
  return out;
}

}  // namespace mpuface
