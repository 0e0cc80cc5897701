#include <imrl/conformance/gtest.hpp>

#include <imrl/registry/registry.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <memory>

namespace imrl::conformance {

namespace {

std::string failure_message(const check_result& r) {
  std::string text =
      fmt::format("{} failed\n  expected: {}\n  actual:   {}\n  cause:    {}", r.name, r.expected, r.actual, r.cause);
  if (!r.output.empty()) text += fmt::format("\n  output:\n{}", r.output);
  return text;
}

void report(const check_result& r) {
  if (r.result == verdict::fail) ADD_FAILURE() << failure_message(r);
}

class check_test final : public testing::Test {
public:
  check_test(std::filesystem::path path, std::string name, options opts)
      : path_(std::move(path)), name_(std::move(name)), opts_(std::move(opts)) {}
  void TestBody() override {
    const check_result r = run_check(path_, name_, opts_);
    if (r.result == verdict::skip) GTEST_SKIP() << r.cause;
    report(r);
  }

private:
  std::filesystem::path path_;
  std::string name_;
  options opts_;
};

/// plugin.load has already run, to find the kind: its test reports that result.
class load_test final : public testing::Test {
public:
  explicit load_test(check_result result) : result_(std::move(result)) {}
  void TestBody() override { report(result_); }

private:
  check_result result_;
};

std::string test_name(std::string_view check) {
  std::string name(check);
  std::replace(name.begin(), name.end(), '.', '_');
  return name;
}

} // namespace

options test_options(const std::filesystem::path& builtin_dir) {
  options opts;
  if (!builtin_dir.empty()) opts.environment_path = registry::registry::default_search_path(builtin_dir);
  return opts;
}

void register_tests(const std::filesystem::path& path, const options& opts, const std::string& suite) {
  const probe_result found = probe(path, opts);
  testing::RegisterTest(suite.c_str(), "plugin_load", nullptr, nullptr, __FILE__, __LINE__,
                        [result = found.load]() -> testing::Test* { return new load_test(result); });
  if (found.load.result != verdict::pass) return;
  for (const check_info& c : catalogue()) {
    if (c.name == "plugin.load" || (c.kind && c.kind != found.kind)) continue;
    if (!opts.only.empty() && std::find(opts.only.begin(), opts.only.end(), c.name) == opts.only.end()) continue;
    testing::RegisterTest(
        suite.c_str(), test_name(c.name).c_str(), nullptr, nullptr, __FILE__, __LINE__,
        [path, name = std::string(c.name), opts]() -> testing::Test* { return new check_test(path, name, opts); });
  }
}

} // namespace imrl::conformance
