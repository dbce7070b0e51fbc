// The OpenCL matcher prepared from a source of templates (Matcher::prepare_streamed, one
// template held at a time) against the same matcher prepared with the gallery's items: the
// same device bytes and bit-identical results on every device, with a source that is called
// twice for each item from several threads; a source that changes a template between the passes
// is refused, a source's own error comes out with its kind, and the CPU matchers say they do not
// stream.
#include <gtest/gtest.h>

#include <atomic>

#include "match_adaptive_ocl_fixture.hpp"
#include "test_util.hpp"

namespace mpuface::ocl_test {
namespace {

TEST(MatchAdaptiveOclStream, StreamedArenaMatchesTheItemsArena) {
  const std::vector<GalleryItem> items = gallery();
  std::vector<const Scan*> probes;
  std::vector<Scan> crops;
  for (const EnrollResult& e : enrolled()) crops.push_back(subsample(e.registered, 1500));
  for (const Scan& c : crops) probes.push_back(&c);
  std::vector<MatchPair> pairs;
  for (std::size_t p = 0; p < probes.size(); ++p) {
    for (std::size_t i = 0; i < items.size(); ++i)
      pairs.push_back({p, i, Eigen::Isometry3d::Identity()});
  }
  for (const cl::DeviceInfo& device : devices()) {
    SCOPED_TRACE(device.name);
    const Matcher& reference = ocl(device);
    auto streamed = make_adaptive_ocl_matcher(MatcherOptions{std::to_string(device.index), 0});
    ASSERT_TRUE(streamed->streams_templates());
    std::vector<std::atomic<int>> calls(items.size());  // called from several threads
    streamed->prepare_streamed(items.size(), [&](std::size_t i) {
      ++calls.at(i);
      return *items[i].tmpl;  // a copy, as a store would decode it
    });
    for (const auto& c : calls) EXPECT_EQ(c.load(), 2);  // two passes
    EXPECT_EQ(streamed->gallery_bytes(), reference.gallery_bytes());
    const std::vector<MatchResult> a = reference.match_batch(probes, pairs, IcpSettings{});
    const std::vector<MatchResult> b = streamed->match_batch(probes, pairs, IcpSettings{});
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].score, b[k].score) << "pair " << k;
      EXPECT_EQ(a[k].iterations, b[k].iterations) << "pair " << k;
      EXPECT_EQ(a[k].inliers, b[k].inliers) << "pair " << k;
      EXPECT_TRUE(a[k].pose.matrix() == b[k].pose.matrix()) << "pair " << k;
    }

    // A template whose bricks differ in the second pass (a store changed under the matcher).
    std::atomic<int> seen{0};
    testing::expect_error(
        [&] {
          streamed->prepare_streamed(1, [&](std::size_t) {
            Template t = *items[0].tmpl;
            if (seen++ > 0) {
              t.grid.bricks[0] += 1;
              t.grid.brick_index.resize(
                  static_cast<std::size_t>(t.grid.bricks[0]) * t.grid.bricks[1] * t.grid.bricks[2],
                  -1);
            }
            return t;
          });
        },
        ErrorKind::kInternal, "changed between the two passes");
  }
  // A source's own error comes out as it was thrown (a store's damaged template: kParse).
  if (!devices().empty()) {
    auto m = make_adaptive_ocl_matcher(MatcherOptions{std::to_string(devices()[0].index), 0});
    testing::expect_error(
        [&] {
          m->prepare_streamed(items.size(), [&](std::size_t i) {
            if (i == 1) throw Error(ErrorKind::kParse, "g.db: template 2: checksum mismatch");
            return *items[i].tmpl;
          });
        },
        ErrorKind::kParse, "template 2: checksum mismatch");
  }
  const std::unique_ptr<Matcher> cpu_matcher = make_adaptive_cpu_matcher();
  EXPECT_FALSE(cpu_matcher->streams_templates());
  testing::expect_error([&] { cpu_matcher->prepare_streamed(0, {}); }, ErrorKind::kInternal,
                        "streams_templates() is false");
}

}  // namespace
}  // namespace mpuface::ocl_test
