// GalleryStore::load_template (one template by id, as the OpenCL matcher streams a gallery) and
// load_gallery_index (the gallery without its templates): the same template as load_templates,
// the same subjects, ids, sources and statistics as load_gallery; a damaged blob or an unknown
// id is a clear error.
#include <gtest/gtest.h>

#include "bake/template.hpp"
#include "store/gallery_load.hpp"
#include "store/gallery_store.hpp"
#include "store/sqlite_db.hpp"
#include "store_test_util.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {
namespace load_template_test {  // unity builds share the other store tests' helper names

using testing::one_brick;
using testing::patch;

TEST(GalleryLoadTemplate, OneTemplateAndTheIndexAgreeWithTheWholeLoad) {
  const auto file = testing::temp_dir("load_template") / "g.db";
  std::filesystem::remove(file);
  GalleryStore store = GalleryStore::open(file, true);
  const std::int64_t a =
      store.enroll("ana", one_brick(3), patch(1), std::nullopt, false, CohortStats{0.5, 0.1, 4});
  const std::int64_t b =
      store.enroll("bo", one_brick(5), patch(1), std::nullopt, false, CohortStats{0.25, 0.2, 4});
  store.set_cohort({}, {{a, {0.5, 0.1, 4}}, {b, {0.25, 0.2, 4}}}, {0.4, 0.1}, "adaptive");
  const LoadedGallery whole = load_gallery(store, false);
  const LoadedGallery index = load_gallery_index(store);
  EXPECT_TRUE(index.templates.empty());
  EXPECT_EQ(index.subjects, whole.subjects);
  EXPECT_EQ(index.template_ids, whole.template_ids);
  EXPECT_EQ(index.sources, whole.sources);
  ASSERT_EQ(index.norms.size(), whole.norms.size());
  for (std::size_t i = 0; i < index.norms.size(); ++i)
    EXPECT_EQ(index.norms[i].mean, whole.norms[i].mean);
  EXPECT_EQ(index.norm_scale.mean, 0.4);
  for (std::size_t i = 0; i < whole.size(); ++i) {
    std::uint32_t version = 0;
    const Template t = store.load_template(whole.template_ids[i], &version);
    EXPECT_EQ(version, kTemplateFormatVersion);
    EXPECT_EQ(t.grid.codes, whole.templates[i].grid.codes);
    EXPECT_EQ(t.grid.origin, whole.templates[i].grid.origin);
    EXPECT_EQ(t.meta.source_name, whole.templates[i].meta.source_name);
  }
  testing::expect_error([&] { store.load_template(99); }, ErrorKind::kUsage,
                        "template 99: no such template");
  {
    const sqlite::Database db(file, false);
    db.exec(
        "UPDATE templates SET blob = substr(blob, 1, 40) || X'07' || substr(blob, 42) "
        "WHERE id = " +
        std::to_string(b));
  }
  testing::expect_error([&] { store.load_template(b); }, ErrorKind::kParse,
                        "template " + std::to_string(b) + ": checksum mismatch");
}

}  // namespace load_template_test
}  // namespace
}  // namespace mpuface
