// Depth-camera bodies through `mpuface serve` (host/service/scan_body.cpp): a depth PNG with
// ?format=png&intrinsics=, a PCD in metres in a camera's optical frame with units= and up_axis=,
// each identified against PLY enrollments of the same faces; and the 400s for bad read options.
#include <string>

#include "depth_png_test_util.hpp"
#include "service_test_fixture.hpp"

namespace mpuface::service {
namespace {

using testing::expect_error;
using testing::face;
using testing::json_of;
using testing::Served;

// The camera of the depth probe: 1 mm pixels at 500 mm, depth in quarter millimetres.
constexpr int kDepthWidth = 200, kDepthHeight = 260;
const CameraIntrinsics kDepthCamera{500, 500, 100, 130, 0.25};
constexpr const char* kDepthQuery = "intrinsics=500,500,100,130,0.25";

std::string depth_png_body(const Scan& scan) {
  Eigen::Vector3f eye = Eigen::Vector3f::Zero();
  float front = -1e30f;
  for (const Eigen::Vector3f& p : scan.points) {
    eye += p;
    front = std::max(front, p.z());
  }
  eye /= static_cast<float>(scan.points.size());
  eye.z() = front + 500.0f;
  return mpuface::testing::write_png(
      kDepthWidth,
      mpuface::testing::depth_image(scan, kDepthCamera, eye, kDepthWidth, kDepthHeight));
}

// An unorganised ascii PCD in metres and the optical frame (x right, y down, z forward).
std::string optical_pcd_body(const Scan& scan) {
  const std::string n = std::to_string(scan.points.size());
  std::string out = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH " + n +
                    "\nHEIGHT 1\nPOINTS " + n + "\nDATA ascii\n";
  char line[96];
  for (const Eigen::Vector3f& p : scan.points) {
    std::snprintf(line, sizeof line, "%.9g %.9g %.9g\n", p.x() / 1000.0, -p.y() / 1000.0,
                  (600.0 - p.z()) / 1000.0);
    out += line;
  }
  return out;
}

std::string top_subject(const httplib::Result& r) {
  if (!r) return "no response";
  EXPECT_EQ(r->status, 200) << r->body;
  const nlohmann::json j = json_of(r);
  if (!j.contains("candidates") || j["candidates"].empty()) return "no candidates: " + r->body;
  return j["candidates"][0].value("subject", "");
}

TEST(ServiceDepth, IdentifiesDepthImagesAndPcdsReadWithTheQueryOptions) {
  Served served;
  auto cli = served.client();
  for (const int subject : {1, 2}) {
    const httplib::Result r =
        cli->Put("/v1/subjects/cara" + std::to_string(subject) + "/templates",
                 testing::ply_body(face(subject, "frontal1")), "application/ply");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 201) << r->body;
  }
  const std::string png = depth_png_body(face(1, "frontal2"));
  EXPECT_EQ(top_subject(cli->Post(std::string("/v1/identify?format=png&") + kDepthQuery, png,
                                  "application/octet-stream")),
            "cara1");
  const std::string pcd = optical_pcd_body(face(2, "frontal2"));
  EXPECT_EQ(top_subject(cli->Post("/v1/identify?format=pcd&units=m&up_axis=-y", pcd,
                                  "application/octet-stream")),
            "cara2");
  // Sniffed without ?format=: the PNG signature.
  const httplib::Result verify =
      cli->Post(std::string("/v1/verify/cara1?") + kDepthQuery, png, "application/octet-stream");
  ASSERT_TRUE(verify);
  EXPECT_EQ(verify->status, 200) << verify->body;
  EXPECT_TRUE(json_of(verify).value("accepted", false)) << verify->body;
}

TEST(ServiceDepth, BadReadOptionsAnswer400) {
  Served served;
  auto cli = served.client();
  const std::string png = mpuface::testing::write_png(4, std::vector<std::uint16_t>(12, 800));
  expect_error(cli->Post("/v1/identify?format=png", png, "application/octet-stream"), 400,
               "bad_request", "request body: a depth image needs the camera intrinsics");
  expect_error(cli->Post("/v1/identify?intrinsics=500,500", png, ""), 400, "bad_request",
               "query parameter intrinsics '500,500': 2 values");
  expect_error(cli->Post("/v1/identify?intrinsics=500,-1,2,2", png, ""), 400, "bad_request",
               "fy must be positive");
  expect_error(cli->Post("/v1/identify?format=pcd&units=inch", "FIELDS x y z\n", ""), 400,
               "bad_request", "units 'inch' is not a length unit: mm, cm or m");
  expect_error(cli->Post("/v1/identify?up_axis=x", png, ""), 400, "bad_request",
               "up axis 'x' is not supported");
  expect_error(cli->Post("/v1/identify?format=pcd", "FIELDS x y z\n", ""), 400, "refused_input",
               "request body: the PCD header has no DATA line");
  expect_error(cli->Post("/v1/identify?format=jpg", png, ""), 400, "bad_request",
               "ply, obj, off, wrl, abs, xyz, pcd or png");
}

}  // namespace
}  // namespace mpuface::service
