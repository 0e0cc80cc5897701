#pragma once
// A folder of its own for each test, removed afterwards unless the test failed (to look at).

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace imrl::test {

class scratch_test : public ::testing::Test {
protected:
  void SetUp() override {
    std::string pattern = (std::filesystem::temp_directory_path() / "imrl-robustness-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    root_ = pattern;
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(root_);
  }

  /// `name` inside the test's folder, its parent folders created.
  [[nodiscard]] std::filesystem::path path(const std::string& name) const {
    std::filesystem::create_directories((root_ / name).parent_path());
    return root_ / name;
  }
  [[nodiscard]] std::filesystem::path folder(const std::string& name) const {
    std::filesystem::create_directories(root_ / name);
    return root_ / name;
  }

  std::filesystem::path root_;
};

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_file(const std::filesystem::path& p, const std::string& contents) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << contents;
}

} // namespace imrl::test
