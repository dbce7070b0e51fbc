// Two servers on one gallery file, as two `mpuface serve` processes would be: what one enrolls
// or removes, the other matches or stops matching at its next request (the file is the truth,
// through SQLite's data_version), with no restart.
#include <memory>
#include <string>

#include "service_test_fixture.hpp"

namespace mpuface::service {
namespace {

using testing::face;
using testing::json_of;
using testing::Served;

std::vector<std::string> subjects_in(const nlohmann::json& identify) {
  std::vector<std::string> out;
  for (const auto& c : identify["candidates"]) out.push_back(c["subject"]);
  return out;
}

TEST(ServiceGallery, ASecondServerOnTheSameFileSeesRemovalsAndEnrolments) {
  Served first;
  auto a = first.client();
  for (const int s : {1, 2}) {
    const httplib::Result r = a->Put("/v1/subjects/cara" + std::to_string(s) + "/templates",
                                     testing::ply_body(face(s, "frontal1")), "application/ply");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 201) << r->body;
  }
  std::unique_ptr<Engine> engine;
  ASSERT_TRUE(Engine::open(first.gallery_path(), {}, engine).ok());
  Service second(*engine, ServiceSettings{});
  const int port = second.start("127.0.0.1", 0);
  httplib::Client b("127.0.0.1", port);

  const std::string probe = testing::ply_body(face(2, "frontal2"));
  const httplib::Result removed = b.Delete("/v1/subjects/cara2");
  ASSERT_TRUE(removed);
  ASSERT_EQ(removed->status, 200) << removed->body;
  const httplib::Result after = a->Post("/v1/identify?k=0", probe, "application/ply");
  ASSERT_TRUE(after);
  ASSERT_EQ(after->status, 200) << after->body;
  EXPECT_EQ(subjects_in(json_of(after)), std::vector<std::string>{"cara1"}) << after->body;
  const httplib::Result verify = a->Post("/v1/verify/cara2", probe, "application/ply");
  ASSERT_TRUE(verify);
  EXPECT_EQ(verify->status, 404) << verify->body;

  const httplib::Result enrolled = b.Put("/v1/subjects/cara2b/templates",
                                         testing::ply_body(face(2, "frontal1")), "application/ply");
  ASSERT_TRUE(enrolled);
  ASSERT_EQ(enrolled->status, 201) << enrolled->body;
  const httplib::Result again = a->Post("/v1/identify?k=1", probe, "application/ply");
  ASSERT_TRUE(again);
  ASSERT_EQ(again->status, 200) << again->body;
  EXPECT_EQ(subjects_in(json_of(again)), std::vector<std::string>{"cara2b"}) << again->body;
  second.stop();
}

}  // namespace
}  // namespace mpuface::service
