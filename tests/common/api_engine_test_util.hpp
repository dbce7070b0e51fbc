// Built-in scans and a small gallery shared by the Engine tests.
#pragma once

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "mpuface/engine.hpp"
#include "synth/capture.hpp"
#include "synth/dataset.hpp"
#include "synth/face_model.hpp"
#include "test_util.hpp"

namespace mpuface::testing {

// Subject `subject`'s built-in capture of `category` (seed 5): different subjects are different
// identities, different categories different captures of one.
inline Scan engine_scan(int subject, const std::string& category) {
  static const synth::FaceModel model = synth::subdivide(synth::builtin_face_model());
  return synth::capture_scan(model, synth::make_preset("gavabdb"), 5, subject, category).scan;
}

inline std::string subject_name(int subject) {
  return "s" + std::to_string(subject);
}

// A gallery of subjects 1..3 (frontal1), enrolled once per test binary through the Engine; tests
// that change a gallery work on a copy (copy_base_gallery).
inline const std::filesystem::path& base_gallery() {
  static const std::filesystem::path path = [] {
    const std::filesystem::path dir = process_temp_dir("mpuface_engine_");
    const std::filesystem::path db = dir / "base.db";
    std::unique_ptr<Engine> e;
    EXPECT_TRUE(Engine::open(db.string(), {}, e).ok());
    for (int s = 1; s <= 3; ++s) {
      Enrollment r;
      const Status st = e->enroll(engine_scan(s, "frontal1"), subject_name(s), r);
      EXPECT_TRUE(st.ok()) << st.message;
    }
    return db;
  }();
  return path;
}

inline std::filesystem::path copy_base_gallery(const std::string& tag) {
  const std::filesystem::path to = base_gallery().parent_path() / (tag + ".db");
  std::filesystem::remove(to);
  std::filesystem::copy_file(base_gallery(), to);
  return to;
}

}  // namespace mpuface::testing
