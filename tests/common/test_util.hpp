// Small helpers shared by the test suites.
#pragma once

#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "mpuface/error.hpp"

namespace mpuface::testing {

inline std::filesystem::path test_data(const std::string& name) {
  return std::filesystem::path(MPUFACE_TEST_DATA) / name;
}

// A fresh, empty directory under the system temp folder for one test.
inline std::filesystem::path temp_dir(const std::string& tag) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::filesystem::path dir = std::filesystem::temp_directory_path() / "mpuface_tests" /
                              (std::string(info->test_suite_name()) + "." + info->name() + tag);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// An empty folder `prefix` + the process id under the test temp folder, for fixtures built once
// per test binary; every such folder is removed when the binary exits.
inline std::filesystem::path process_temp_dir(const std::string& prefix) {
  struct Cleanup {
    std::vector<std::filesystem::path> paths;
    ~Cleanup() {
      std::error_code ec;
      for (const std::filesystem::path& p : paths) std::filesystem::remove_all(p, ec);
    }
  };
  static Cleanup cleanup;
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / (prefix + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  cleanup.paths.push_back(dir);
  return dir;
}

// The whole file as bytes ("" when it cannot be read).
inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The shared morphable model ../shared/data/sfm3448; tests that need it skip when it is absent.
inline std::filesystem::path sfm3448_dir() {
  return std::filesystem::path(MPUFACE_SHARED_DATA) / "sfm3448";
}

inline void write_file(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The shortest text that reads back as exactly `value` (std::to_chars).
inline std::string shortest(float value) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, result.ptr);
}

// Runs `fn`, expects an mpuface::Error of `kind` whose message contains `fragment`.
template <typename Fn>
void expect_error(Fn&& fn, ErrorKind kind, const std::string& fragment) {
  try {
    fn();
    ADD_FAILURE() << "expected an error containing '" << fragment << "'";
  } catch (const Error& e) {
    EXPECT_EQ(static_cast<int>(e.kind()), static_cast<int>(kind)) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos)
        << "message '" << e.what() << "' lacks '" << fragment << "'";
  }
}

}  // namespace mpuface::testing
