// The gallery's decision thresholds (GalleryCalibration) as `meta` rows "calibration_*": no
// table of their own, so every schema since 1 can hold them; clear_cohort removes them with the
// cohort they were measured on.
#include <cmath>
#include <limits>
#include <string>

#include "mpuface/error.hpp"
#include "store/gallery_schema.hpp"
#include "store/gallery_store.hpp"
#include "store/gallery_store_impl.hpp"

namespace mpuface {

namespace {

// -infinity (every score passes) is stored as "-inf": to_chars/from_chars have no text for it.
std::string threshold_text(double v) {
  return std::isinf(v) && v < 0 ? "-inf" : gallery_schema::real_text(v);
}

double read_threshold(const sqlite::Database& db, const std::string& key) {
  if (gallery_schema::meta_value(db, key) == "-inf") {
    return -std::numeric_limits<double>::infinity();
  }
  return gallery_schema::meta_real(db, key);
}

}  // namespace

void GalleryStore::set_calibration(const GalleryCalibration& c) {
  const sqlite::Database& db = impl_->db;
  using gallery_schema::real_text;
  sqlite::Transaction tx(db);
  gallery_schema::migrate(db);
  gallery_schema::set_meta_value(db, "calibration_verify_threshold",
                                 threshold_text(c.verify_threshold));
  gallery_schema::set_meta_value(db, "calibration_identify_threshold",
                                 threshold_text(c.identify_threshold));
  gallery_schema::set_meta_value(db, "calibration_target_fmr", real_text(c.target_fmr));
  gallery_schema::set_meta_value(db, "calibration_target_fpir", real_text(c.target_fpir));
  gallery_schema::set_meta_value(db, "calibration_impostor_pairs",
                                 std::to_string(c.impostor_pairs));
  gallery_schema::set_meta_value(db, "calibration_searches", std::to_string(c.searches));
  gallery_schema::set_meta_value(db, "calibration_templates", std::to_string(c.templates));
  gallery_schema::set_meta_value(db, "calibration_matcher", c.matcher);
  gallery_schema::set_meta_value(db, "calibration_normalised", c.normalised ? "1" : "0");
  gallery_schema::set_meta_value(db, "calibration_norm_weight", real_text(c.norm_weight));
  gallery_schema::set_meta_value(db, "calibration_probe_norm_weight",
                                 real_text(c.probe_norm_weight));
  gallery_schema::set_meta_value(db, "calibration_probe_norm_others",
                                 std::to_string(c.probe_norm_others));
  tx.commit();
}

std::optional<GalleryCalibration> GalleryStore::calibration() const {
  const sqlite::Database& db = impl_->db;
  if (gallery_schema::meta_value(db, "calibration_matcher").empty()) return std::nullopt;
  GalleryCalibration c;
  c.verify_threshold = read_threshold(db, "calibration_verify_threshold");
  c.identify_threshold = read_threshold(db, "calibration_identify_threshold");
  c.target_fmr = gallery_schema::meta_real(db, "calibration_target_fmr");
  c.target_fpir = gallery_schema::meta_real(db, "calibration_target_fpir");
  const auto count = [&](const char* key) {
    const double v = gallery_schema::meta_real(db, key);
    if (!(v >= 0 && v < 1e15) || v != std::floor(v)) {
      throw Error(ErrorKind::kParse, db.file() + ": meta '" + key + "' is not a count");
    }
    return static_cast<std::size_t>(v);
  };
  c.impostor_pairs = count("calibration_impostor_pairs");
  c.searches = count("calibration_searches");
  c.templates = count("calibration_templates");
  c.matcher = gallery_schema::meta_value(db, "calibration_matcher");
  c.normalised = gallery_schema::meta_value(db, "calibration_normalised") == "1";
  c.norm_weight = gallery_schema::meta_real(db, "calibration_norm_weight");
  // Absent (0) in calibrations made before the per-probe normalisation: the top score.
  c.probe_norm_weight = gallery_schema::meta_real(db, "calibration_probe_norm_weight");
  c.probe_norm_others = count("calibration_probe_norm_others");
  return c;
}

}  // namespace mpuface
