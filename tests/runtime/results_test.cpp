#include <imrl/runtime/results.hpp>
#include <imrl/runtime/sha256.hpp>

#include "learner_reports.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace {

using namespace imrl::runtime;
constexpr double inf = std::numeric_limits<double>::infinity();

TEST(Sha256, MatchesTheStandardTestVectors) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(AcquisitionStep, IsTheFirstEvaluationFromWhichEightOfTenAreAchieved) {
  std::vector<std::int64_t> at;
  for (int i = 1; i <= 20; ++i) at.push_back(250 * i);
  // Achieved at evaluation 2 once, then from evaluation 5 on with two misses in its window.
  std::vector<bool> achieved(20, false);
  achieved[1] = true;
  for (int i = 4; i < 20; ++i) achieved[i] = true;
  achieved[6] = achieved[9] = false;
  EXPECT_EQ(acquisition_step(achieved, at), 250 * 5);
  // Three misses in every window that starts at an achieved evaluation: never acquired.
  std::vector<bool> sparse(20, false);
  for (int i = 0; i < 20; i += 3) sparse[i] = true;
  EXPECT_EQ(acquisition_step(sparse, at), -1);
}

TEST(AcquisitionStep, UsesAllEvaluationsAsTheWindowWhenThereAreFewerThanTen) {
  EXPECT_EQ(acquisition_step({false, true, true, true, true}, {10, 20, 30, 40, 50}), -1) << "4 of 5 < 80%";
  EXPECT_EQ(acquisition_step({true, true, true, true, true}, {10, 20, 30, 40, 50}), 10);
  EXPECT_EQ(acquisition_step({}, {}), -1);
}

TEST(Quantile, InterpolatesLinearlyAndTreatsInfinityAsLargest) {
  EXPECT_DOUBLE_EQ(quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile({1, 2, 3, 4, 5}, 0.25), 2.0);
  EXPECT_DOUBLE_EQ(quantile({10, 20, inf}, 0.5), 20.0);
  EXPECT_TRUE(std::isinf(quantile({10, inf, inf}, 0.5)));
  EXPECT_TRUE(std::isinf(quantile({10, 20, inf}, 0.75)));
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
}

/// A new empty folder for one test, named for it and this process.
std::filesystem::path empty_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / (name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(WriteFileAtomically, ReplacesTheFileAndLeavesNoTemporary) {
  const auto dir = empty_dir("imrl-atomic");
  write_file_atomically(dir / "x.csv", "old\n");
  write_file_atomically(dir / "x.csv", "new\n");
  std::ifstream in(dir / "x.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "new");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator{}), 1);
  EXPECT_THROW(write_file_atomically(dir / "missing-folder" / "y.csv", "z"), user_error);
  std::filesystem::remove_all(dir);
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(LearnerReports, ScalarsGoToLearnerCsvAndEachTableToItsOwnFile) {
  const auto dir = empty_dir("imrl-reports");
  manifest m;
  m.variants.resize(2);
  m.variants[0].variant = "paper";
  m.variants[1].variant = "flat";
  std::vector<run_result> results(3);
  results[0].ok = true;
  results[0].seed = 4;
  const auto report = [](std::int64_t step, std::string_view text) {
    const nlohmann::json parsed = nlohmann::json::parse(text);
    EXPECT_EQ(report_problem(parsed), std::nullopt) << text;
    return digest_report(step, parsed);
  };
  results[0].reports = {
      report(250, R"({"steps":250,"options":[{"event":"light_on","calls":0}],"option_calls":[]})"),
      report(500, R"({"steps":500,"options":[{"event":"light_on","calls":2},{"event":"a, \"b\"","calls":1,"x":0.5}]})")};
  results[1].variant_index = 1;
  results[1].ok = true;
  // Its columns are not the file's first: its cells are placed one by one.
  results[1].reports = {report(500, R"({"steps":500,"fresh":true,"options":[{"event":"bell","more":null}]})")};
  results[2].variant_index = 1;
  results[2].seed = 1;
  results[2].reports = {report(500, R"({"steps":1,"options":[{"event":"failed runs are not written"}]})")};
  EXPECT_EQ(write_learner_reports(dir, m, results),
            (std::vector<std::string>{"learner.csv", "learner_option_calls.csv", "learner_options.csv"}));
  EXPECT_EQ(read_text(dir / "learner.csv"), "variant,seed,step,steps,fresh,phase\n"
                                            "paper,4,250,250,,main\n"
                                            "paper,4,500,500,,main\n"
                                            "flat,0,500,500,1,main\n");
  // A report's members come in the order of its JSON object (nlohmann-json: by name); a column that
  // a later row brings follows those seen before.
  EXPECT_EQ(read_text(dir / "learner_options.csv"), "variant,seed,step,calls,event,x,more,phase\n"
                                                    "paper,4,250,0,light_on,,,main\n"
                                                    "paper,4,500,2,light_on,,,main\n"
                                                    "paper,4,500,1,\"a, \"\"b\"\"\",0.5,,main\n"
                                                    "flat,0,500,,bell,,,main\n");
  EXPECT_EQ(read_text(dir / "learner_option_calls.csv"), "variant,seed,step,phase\n");
  std::filesystem::remove_all(dir);
}

TEST(LearnerReports, ASweepPointsNameIsQuotedAsInTheOtherFiles) {
  const auto dir = empty_dir("imrl-point-reports");
  manifest m;
  m.variants.resize(1);
  m.variants[0].variant = "gamma=0.8,tau=0.25"; // a point of a sweep over two settings
  std::vector<run_result> results(1);
  results[0].ok = true;
  results[0].reports = {digest_report(250, {{"steps", 250}, {"options", {{{"event", "bell"}}}}})};
  write_learner_reports(dir, m, results);
  EXPECT_EQ(read_text(dir / "learner.csv"), "variant,seed,step,steps,phase\n\"gamma=0.8,tau=0.25\",0,250,250,main\n");
  EXPECT_EQ(read_text(dir / "learner_options.csv"),
            "variant,seed,step,event,phase\n\"gamma=0.8,tau=0.25\",0,250,bell,main\n");
  std::filesystem::remove_all(dir);
}

TEST(LearnerReports, AReportIsDigestedIntoTheRowsOfItsFiles) {
  const nlohmann::json parsed = {{"steps", 7},
                                 {"ratio", std::numeric_limits<double>::infinity()},
                                 {"done", false},
                                 {"note", nullptr},
                                 {"rows", {{{"b", -2}, {"a", "x,y"}}, {{"c", 2.5}, {"a", "say \"hi\""}}, nlohmann::json::object()}},
                                 {"none", nlohmann::json::array()}};
  ASSERT_EQ(report_problem(parsed), std::nullopt);
  const learner_report digest = digest_report(40, parsed);
  EXPECT_EQ(digest.step, 40);
  ASSERT_EQ(digest.tables.size(), 3U);
  // The scalars first, by name; a number that is not finite is empty, as JSON has it null.
  EXPECT_EQ(digest.tables[0], (report_table{"", {"done", "note", "ratio", "steps"}, {"0,,,7"}}));
  EXPECT_EQ(digest.tables[1], (report_table{"none", {}, {}}));
  // Columns in the order the rows first give them, each row's by name.
  EXPECT_EQ(digest.tables[2],
            (report_table{"rows", {"a", "b", "c"}, {"\"x,y\",-2,", "\"say \"\"hi\"\"\",,2.5", ",,"}}));
}

TEST(LearnerReports, TextThatIsNotUtf8IsAProblem) {
  EXPECT_EQ(report_problem({{"rows", {{{"name", "caf\xc3\xa9"}}}}}), std::nullopt);
  EXPECT_EQ(report_problem({{"rows", {{{"name", "caf\xe9"}}}}}),
            "table 'rows': column 'name' holds text that is not UTF-8");
  EXPECT_EQ(report_problem({{"label", "\xc0\xaf"}}), "member 'label' holds text that is not UTF-8"); // overlong '/'
  EXPECT_EQ(report_problem({{"label", "\xed\xa0\x80"}}), "member 'label' holds text that is not UTF-8"); // a surrogate
}

TEST(LearnerReports, NamesTheFilesItWrites) {
  EXPECT_TRUE(is_learner_report_file("learner.csv"));
  EXPECT_TRUE(is_learner_report_file("learner_options.csv"));
  EXPECT_FALSE(is_learner_report_file("learner_.csv"));
  EXPECT_FALSE(is_learner_report_file("learner_notes.txt"));
  EXPECT_FALSE(is_learner_report_file("learner-options.csv"));
  EXPECT_FALSE(is_learner_report_file("episodes.csv"));
}

} // namespace
