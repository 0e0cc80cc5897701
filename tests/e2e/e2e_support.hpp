#pragma once
/// What the end-to-end tests share: the real host run as a command, files read whole, and a
/// fixture with a scratch folder per test (kept when the test fails).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

namespace imrl::e2e_support {

namespace fs = std::filesystem;

struct command_result {
  int status;
  std::string output; // stdout and stderr together
};

inline command_result host(const std::string& args) {
  const std::string command = std::string("'") + IMRL_HOST + "' " + args + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return {-1, "popen failed"};
  std::string out;
  std::array<char, 4096> buf{};
  for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0;) out.append(buf.data(), n);
  const int raw = ::pclose(pipe);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, out};
}

/// The file at `p` whole; a gzip file (a name ending in .gz, such as intrinsic.csv.gz) unpacked.
inline std::string read(const fs::path& p) {
  if (p.extension() == ".gz") {
    gzFile in = gzopen(p.c_str(), "rb");
    if (in == nullptr) return {};
    std::string text;
    std::array<char, 1 << 16> buf{};
    for (int n; (n = gzread(in, buf.data(), static_cast<unsigned>(buf.size()))) > 0;)
      text.append(buf.data(), static_cast<std::size_t>(n));
    gzclose(in);
    return text;
  }
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline std::string data(const std::string& name) { return std::string(IMRL_E2E_DATA) + "/" + name; }

class e2e : public ::testing::Test {
protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("imrl-e2e-") + info->name() + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  fs::path out(const std::string& name) const { return dir_ / name; }
  fs::path dir_;
};

} // namespace imrl::e2e_support
