// The reference face (face/reference_face.hpp) is an asset made by a tool, not synthesised at run
// time: building it again from the built-in model gives the committed file byte for byte, and the
// frame refinement uses exactly that file's points and normals.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "face/frame_refine.hpp"
#include "face/reference_face.hpp"
#include "mpuface/scan_io.hpp"
#include "synth/reference_face.hpp"

namespace mpuface {
namespace {

TEST(FaceReferenceAsset, RebuildingItGivesTheCommittedBytes) {
  const std::filesystem::path asset =
      std::filesystem::path(MPUFACE_SOURCE_DIR) / "host/face/assets" / kReferenceFaceAsset;
  const std::string committed = read_file_bytes(asset);
  const std::string rebuilt = format_scan(synth::build_reference_upper_face(), ScanFormat::kPly);
  ASSERT_EQ(rebuilt.size(), committed.size())
      << "regenerate it: build/bin/mpuface_reference_face " << asset.string();
  EXPECT_TRUE(rebuilt == committed) << "same size, other bytes: regenerate " << asset.string();
}

TEST(FaceReferenceAsset, TheRefinementUsesTheEmbeddedFile) {
  const Scan& used = reference_upper_face();
  const Scan file = read_scan(std::filesystem::path(MPUFACE_SOURCE_DIR) / "host/face/assets" /
                              kReferenceFaceAsset);
  ASSERT_GT(used.points.size(), 10000u);
  ASSERT_EQ(used.points.size(), file.points.size());
  ASSERT_TRUE(used.has_normals());
  for (std::size_t i = 0; i < used.points.size(); ++i) {
    ASSERT_EQ(used.points[i], file.points[i]) << "point " << i;
    ASSERT_EQ(used.normals[i], file.normals[i]) << "normal " << i;
  }
}

}  // namespace
}  // namespace mpuface
