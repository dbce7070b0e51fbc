// The evaluation protocol (host/eval/protocol.hpp): manifest roles, the gallery category
// (GavabDB: frontal1 against the rest), GavabDB file names without a manifest, the probe
// category filter, and the errors naming the folder.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <unistd.h>

#include "eval/protocol.hpp"
#include "mpuface/error.hpp"

namespace mpuface::eval {
namespace {

struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& name)
      : path(std::filesystem::path(::testing::TempDir()) /
             ("mpuface_protocol_" + name + "_" + std::to_string(getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  void touch(const std::string& file) const { std::ofstream(path / file) << "x"; }
  void write(const std::string& file, const std::string& text) const {
    std::ofstream(path / file) << text;
  }
};

ErrorKind kind_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.kind();
  }
  return ErrorKind::kInternal;
}

TEST(EvalProtocol, GavabDbFileNamesGiveFrontal1AgainstTheRest) {
  const TempDir d("names");
  for (const char* f : {"cara2_frontal1.wrl", "cara2_sonrisa.wrl", "cara10_frontal1.wrl",
                        "cara10_arriba.WRL", "cara10_frontal2.wrl", "readme.txt", "cara_x.wrl"}) {
    d.touch(f);
  }
  const Protocol p = make_protocol(d.path, "frontal1", {}, true);
  EXPECT_FALSE(p.from_manifest);
  ASSERT_EQ(p.gallery.size(), 2u);
  EXPECT_EQ(p.gallery[0].subject, "cara2");  // natural order: cara2 before cara10
  EXPECT_EQ(p.gallery[1].subject, "cara10");
  ASSERT_EQ(p.probes.size(), 3u);
  EXPECT_EQ(p.probes[0].subject, "cara2");
  EXPECT_EQ(p.probes[0].category, "sonrisa");
  EXPECT_NE(p.description.find("probes = every other scan (3: "), std::string::npos)
      << p.description;

  const Protocol up = make_protocol(d.path, "frontal1", {"arriba"}, true);
  ASSERT_EQ(up.probes.size(), 1u);
  EXPECT_EQ(up.probes[0].category, "arriba");
  const Protocol neutral2 = make_protocol(d.path, "frontal2", {}, true);
  ASSERT_EQ(neutral2.gallery.size(), 1u);  // only cara10 has a frontal2
  EXPECT_EQ(neutral2.gallery[0].subject, "cara10");
  EXPECT_EQ(neutral2.probes.size(), 4u);
  // Several gallery categories: a template of each a subject (several captures), the rest
  // probes.
  const Protocol both = make_protocol(d.path, "frontal1,frontal2", {}, true);
  ASSERT_EQ(both.gallery.size(), 3u);  // cara2: frontal1; cara10: frontal1 and frontal2
  EXPECT_EQ(both.gallery[1].subject, "cara10");
  EXPECT_EQ(both.gallery[2].subject, "cara10");
  ASSERT_EQ(both.probes.size(), 2u);
  for (const ProbeJob& probe : both.probes) EXPECT_NE(probe.category.rfind("frontal", 0), 0u);
  EXPECT_NE(both.description.find("(each category)"), std::string::npos) << both.description;
}

TEST(EvalProtocol, ManifestRolesDecideUnlessTheCategoryIsForced) {
  const TempDir d("roles");
  d.write("manifest.csv",
          "subject,role,category,path\n"
          "a,gallery,frontal2,a2.ply\n"
          "a,probe,frontal1,a1.ply\n"
          "a,probe,sonrisa,as.ply\n"
          "b,gallery,frontal2,b2.ply\n"
          "b,probe,sonrisa,bs.ply\n"
          "b,train,frontal1,b1.ply\n");
  const Protocol roles = make_protocol(d.path, "frontal1", {}, true);
  EXPECT_TRUE(roles.manifest_roles);
  ASSERT_EQ(roles.gallery.size(), 2u);
  EXPECT_EQ(roles.gallery[0].path, d.path / "a2.ply");
  ASSERT_EQ(roles.probes.size(), 3u);  // the 'train' row is neither
  EXPECT_EQ(roles.probes[0].category, "frontal1");

  const Protocol forced = make_protocol(d.path, "frontal1", {}, false);
  EXPECT_FALSE(forced.manifest_roles);
  ASSERT_EQ(forced.gallery.size(), 2u);  // a1 and b1, whatever their roles
  EXPECT_EQ(forced.gallery[1].path, d.path / "b1.ply");
  EXPECT_EQ(forced.probes.size(), 4u);
}

TEST(EvalProtocol, ErrorsNameTheFolder) {
  const TempDir d("empty");
  d.touch("notes.txt");
  try {
    make_protocol(d.path, "frontal1", {}, true);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_NE(std::string(e.what()).find(d.path.string()), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cara<N>_<category>"), std::string::npos);
  }
  EXPECT_EQ(kind_of([&] { make_protocol(d.path / "missing", "frontal1", {}, true); }),
            ErrorKind::kIo);
  d.touch("cara1_frontal1.wrl");
  EXPECT_EQ(kind_of([&] { make_protocol(d.path, "frontal1", {}, true); }),
            ErrorKind::kUsage);  // a gallery but no probes
  EXPECT_EQ(make_protocol(d.path, "frontal1", {}, true, false).gallery.size(), 1u);  // distractors
  EXPECT_EQ(kind_of([&] { make_protocol(d.path, "gesto", {}, true); }), ErrorKind::kUsage);
  d.write("manifest.csv", "subject,role\nx,gallery\n");  // no category / path columns
  EXPECT_EQ(kind_of([&] { make_protocol(d.path, "frontal1", {}, true); }), ErrorKind::kParse);
}

}  // namespace
}  // namespace mpuface::eval
