// Replays every saved fuzz input (the inputs that once broke the manifest code, and the seed
// corpus: the ready manifests and the test data) through the fuzz target's checks, in every
// build, with the message each must give where one is known.
#include "manifest_input.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<fs::path> inputs() {
  std::vector<fs::path> files;
  for (const char* dir : {IMRL_FUZZ_REGRESSIONS, IMRL_SOURCE_DIR "/manifests", IMRL_SOURCE_DIR "/tests/e2e/data"})
    for (const auto& item : fs::directory_iterator(dir))
      if (item.is_regular_file() && item.path().extension() != ".txt") files.push_back(item.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(FuzzRegressions, EverySavedInputIsHandledWell) {
  const std::vector<fs::path> files = inputs();
  ASSERT_GE(files.size(), 4U);
  for (const fs::path& file : files) {
    const auto problem = imrl::fuzz::manifest_input_problem(read(file));
    EXPECT_FALSE(problem) << file << ": " << *problem;
  }
}

/// The message `input` is refused with, or "resolved".
std::string refusal(std::string_view input) {
  const std::size_t nul = input.find('\0');
  const imrl::runtime::manifest_source source{"fuzz.json", std::string(input.substr(0, nul)), "/nonexistent"};
  try {
    nlohmann::json doc = imrl::runtime::parse_manifest(source);
    if (nul != std::string_view::npos) imrl::runtime::apply_override(doc, input.substr(nul + 1));
    imrl::fuzz::in_tree_plugins plugins;
    static_cast<void>(imrl::runtime::resolve_manifest(doc, source, plugins));
  } catch (const imrl::runtime::user_error& e) {
    return e.what();
  }
  return "resolved";
}

// Found by the fuzzer: a manifest nested a million deep overflowed the stack (the JSON library
// copies and merges values recursively). It is refused before it is parsed.
TEST(FuzzRegressions, DeepNestingIsRefusedBeforeItCanExhaustTheStack) {
  const std::string head = R"({"name": "deep", "description": )";
  const std::size_t depth = 1000000;
  const std::string deep = head + std::string(depth, '[') + std::string(depth, ']') + "}";
  // The outer object is level 1, so the 100th bracket opens level 101.
  EXPECT_EQ(refusal(deep), "[imrl.manifest.too_deep] fuzz.json:1:" + std::to_string(head.size() + 100) +
                               ": the manifest nests arrays and objects more than 100 deep; no manifest needs that (a "
                               "real one nests about six): is the file damaged?");
  // Brackets inside strings do not count.
  const std::string quoted = head + "\"" + std::string(depth, '[') + "\"}";
  EXPECT_NE(refusal(quoted).find("[imrl.manifest.missing_key]"), std::string::npos) << refusal(quoted);

  const std::string valid = read(IMRL_SOURCE_DIR "/manifests/gridworld.json");
  EXPECT_EQ(refusal(valid + '\0' + "/description=" + std::string(depth, '[') + std::string(depth, ']')),
            "[imrl.manifest.override] override '/description=[[[[[[[[[[[[[[[[[[[[[[[[[[[...': its pointer or its value "
            "nests more than 100 deep");
  std::string long_pointer;
  for (std::size_t i = 0; i < 200000; ++i) long_pointer += "/a";
  EXPECT_EQ(refusal(valid + '\0' + long_pointer + "=1"),
            "[imrl.manifest.override] override '/a/a/a/a/a/a/a/a/a/a/a/a/a/a/a/a/a/a/a/a...': its pointer or its value "
            "nests more than 100 deep");
}

// A seed count is a number of runs: one too large for memory is a range error, not an allocation.
TEST(FuzzRegressions, AHugeSeedCountIsARangeError) {
  const std::string manifest = R"({"name": "many", "environment": {"plugin": "imrl/gridworld-v1"},
    "learner": {"plugin": "imrl/q-learning-v1"}, "steps": 10, "seeds": 2000000000})";
  EXPECT_EQ(refusal(manifest), "[imrl.manifest.range] fuzz.json:2: /seeds: 2000000000 is outside [1, 100000]");
  EXPECT_EQ(refusal(manifest + '\0' + "/seeds={\"count\": 100001}"),
            "[imrl.manifest.range] fuzz.json:2: /seeds/count: 100001 is outside [1, 100000]");
}

// Found by the fuzzer: a key with a NUL in it ("ev\u0000on") ended the message at the NUL wherever
// it was read as a C string, so it named neither the whole key nor what was wrong. Control
// characters in messages are written as JSON escapes.
TEST(FuzzRegressions, AControlCharacterInAKeyIsWrittenOutInTheMessage) {
  EXPECT_EQ(refusal(read(IMRL_FUZZ_REGRESSIONS "/nul-in-a-key.json")),
            "[imrl.manifest.unknown_key] fuzz.json:3: /ev\\u0000on: unknown top-level key; expected one of name, "
            "description, environment, representation, learner, motivation, steps, seeds, evaluation, task, output, "
            "plugin_path, run_base, variants, baseline, occupancy, sweep, sweep_mode, phases");
}

TEST(FuzzRegressions, AMessageMustNameThePointerOfItsValueAndWhatIsWrong) {
  using imrl::fuzz::names_a_pointer;
  EXPECT_TRUE(names_a_pointer("manifest.range", ":7: /seeds: 0 is outside [1, 100000]"));
  EXPECT_TRUE(names_a_pointer("manifest.range", ": /seeds/count: 100001 is outside [1, 100000]"));
  EXPECT_TRUE(names_a_pointer("manifest.type", ":1: expected the manifest to be an object, found an array"));
  EXPECT_TRUE(names_a_pointer("manifest.syntax", ":3:9: syntax error"));
  EXPECT_FALSE(names_a_pointer("manifest.range", ":7: 0 is outside [1, 100000]"));
  EXPECT_FALSE(names_a_pointer("manifest.type", ": /seeds"));
  EXPECT_FALSE(names_a_pointer("manifest.type", " /seeds: wrong"));
}

// Found by the fuzzer: a sweep over a pointer outside what a variant may change is refused with
// the sweep's own id, which the target did not yet know.
TEST(FuzzRegressions, ASweepOverAPointerElsewhereIsASweepError) {
  EXPECT_EQ(refusal(read(IMRL_FUZZ_REGRESSIONS "/sweep-points-elsewhere.json")),
            "[imrl.manifest.sweep] fuzz.json:5: /sweep/~1sotivation~10~1params~1beta: a sweep may change only what a "
            "variant may change, environment, representation, learner, motivation, steps, evaluation, task, phases; "
            "'/sotivation/0/params/beta' points elsewhere");
}

// A key given twice was read as its last value, and a real too small for a double as 0, without
// a word: each is refused, where it is written.
TEST(FuzzRegressions, AKeyGivenTwiceAndARealThatUnderflowsAreRefusedWhereWritten) {
  EXPECT_EQ(refusal(read(IMRL_FUZZ_REGRESSIONS "/duplicate-key.json")),
            "[imrl.manifest.duplicate] fuzz.json:3: /steps: the key 'steps' appears twice in one object, at lines 2 "
            "and 3; JSON would keep only the last without a word, so give it once");
  EXPECT_EQ(refusal(read(IMRL_FUZZ_REGRESSIONS "/real-underflowing-to-zero.json")),
            "[imrl.manifest.range] fuzz.json:2: /learner/params/alpha: 1e-400 is too small for a double, which would "
            "read it as 0; write 0, or a number of magnitude at least 2.2e-308");
}

// A name names a folder: one too long for a folder's name was refused only by the run's mkdir, and
// a bidirectional override in it could make the name display as another.
TEST(FuzzRegressions, ANameTooLongOrWithABidirectionalOverrideIsRefused) {
  EXPECT_EQ(refusal(read(IMRL_FUZZ_REGRESSIONS "/name-of-256-bytes.json")),
            "[imrl.manifest.name] fuzz.json:1: /name: the name \"nnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnn...\" is 256 "
            "bytes long, but it names a folder, and a folder's name has at most 255 bytes; choose a shorter one");
  EXPECT_EQ(refusal(read(IMRL_FUZZ_REGRESSIONS "/bidi-override-in-the-name.json")),
            "[imrl.manifest.name] fuzz.json:1: /name: \"bidi\\u202etxt.exe\" contains a Unicode control or "
            "bidirectional formatting character: the name names the default run directory runs/<name>, so it may "
            "hold no path separator, '..', leading dot or control character; choose the run directory with "
            "\"output\" (or --out) instead");
}

// Every ready manifest is a seed of the fuzzer's corpus: each must resolve against the in-tree
// plugins, or the fuzzer would start from refusals.
TEST(FuzzRegressions, TheSeedManifestsResolve) {
  for (const auto& item : fs::directory_iterator(IMRL_SOURCE_DIR "/manifests"))
    EXPECT_EQ(refusal(read(item.path())), "resolved") << item.path();
}

} // namespace
