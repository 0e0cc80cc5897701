// The per-run store: records that read back bit for bit and refuse damage, the sweep's identity,
// and what --resume refuses.
#include "linked_plugins.hpp"
#include "scratch.hpp"

#include <imrl/runtime/results.hpp>
#include <imrl/runtime/run_store.hpp>
#include <imrl/runtime/sha256.hpp>

#include "run_record.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using namespace imrl::runtime;
using imrl::test::faulty_manifest;
using imrl::test::read_file;
using imrl::test::resolve_linked;
using imrl::test::write_file;

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

void expect_identical(const run_result& a, const run_result& b) {
  EXPECT_EQ(a.variant_index, b.variant_index);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.ok, b.ok);
  EXPECT_EQ(a.error, b.error);
  EXPECT_EQ(a.interrupted, b.interrupted);
  EXPECT_TRUE(same_bits(a.seconds, b.seconds));
  EXPECT_EQ(a.steps_done, b.steps_done);
  EXPECT_EQ(a.event_names, b.event_names);
  ASSERT_EQ(a.intrinsic.size(), b.intrinsic.size());
  for (std::size_t i = 0; i < a.intrinsic.size(); ++i) {
    EXPECT_EQ(a.intrinsic[i].step, b.intrinsic[i].step);
    EXPECT_EQ(a.intrinsic[i].event, b.intrinsic[i].event);
    EXPECT_TRUE(same_bits(a.intrinsic[i].reward, b.intrinsic[i].reward)) << i;
  }
  EXPECT_EQ(a.signal_count, b.signal_count);
  ASSERT_EQ(a.intrinsic_raw.size(), b.intrinsic_raw.size());
  for (std::size_t i = 0; i < a.intrinsic_raw.size(); ++i) EXPECT_TRUE(same_bits(a.intrinsic_raw[i], b.intrinsic_raw[i]));
  ASSERT_EQ(a.evaluation.size(), b.evaluation.size());
  for (std::size_t i = 0; i < a.evaluation.size(); ++i) {
    EXPECT_EQ(a.evaluation[i].step, b.evaluation[i].step);
    EXPECT_EQ(a.evaluation[i].event, b.evaluation[i].event);
    EXPECT_EQ(a.evaluation[i].steps, b.evaluation[i].steps);
    EXPECT_EQ(a.evaluation[i].achieved, b.evaluation[i].achieved);
  }
  ASSERT_EQ(a.episodes.size(), b.episodes.size());
  for (std::size_t i = 0; i < a.episodes.size(); ++i) {
    EXPECT_EQ(a.episodes[i].episode, b.episodes[i].episode);
    EXPECT_EQ(a.episodes[i].start_step, b.episodes[i].start_step);
    EXPECT_EQ(a.episodes[i].steps, b.episodes[i].steps);
    EXPECT_TRUE(same_bits(a.episodes[i].return_ext, b.episodes[i].return_ext));
    EXPECT_TRUE(same_bits(a.episodes[i].return_int, b.episodes[i].return_int));
  }
  ASSERT_EQ(a.occupancy.size(), b.occupancy.size());
  for (std::size_t i = 0; i < a.occupancy.size(); ++i) {
    EXPECT_EQ(a.occupancy[i].feature, b.occupancy[i].feature);
    EXPECT_EQ(a.occupancy[i].value, b.occupancy[i].value);
    EXPECT_EQ(a.occupancy[i].steps, b.occupancy[i].steps);
    EXPECT_EQ(a.occupancy[i].phase, b.occupancy[i].phase);
  }
  ASSERT_EQ(a.phase_rewards.size(), b.phase_rewards.size());
  for (std::size_t i = 0; i < a.phase_rewards.size(); ++i) {
    EXPECT_EQ(a.phase_rewards[i].first_reward_step, b.phase_rewards[i].first_reward_step);
    EXPECT_EQ(a.phase_rewards[i].late_reward, b.phase_rewards[i].late_reward);
    EXPECT_EQ(a.phase_rewards[i].late_steps, b.phase_rewards[i].late_steps);
  }
  ASSERT_EQ(a.reports.size(), b.reports.size());
  for (std::size_t i = 0; i < a.reports.size(); ++i) {
    EXPECT_EQ(a.reports[i].step, b.reports[i].step);
    EXPECT_TRUE(a.reports[i] == b.reports[i]) << "report " << i;
  }
}

/// A result with every field set, and doubles that a decimal round trip could get wrong.
run_result awkward_result() {
  run_result r;
  r.seed = 3;
  r.ok = false;
  r.error = "[imrl.plugin.exception] a reason, with \"quotes\",\nand a new line";
  r.seconds = 0.1 + 0.2;
  r.steps_done = 1234;
  r.event_names = {"light_on", "", "bell"};
  r.intrinsic = {{1, 0, -0.0}, {7, 2, std::numeric_limits<double>::denorm_min()}, {9, 1, 1e308}};
  r.signal_count = 2;
  r.intrinsic_raw = {1.0 / 3.0, -2.5, std::nextafter(1.0, 2.0), 0.0, 5e-324, -1e-300};
  r.evaluation = {{250, 0, 17, true}, {250, 2, 150, false}};
  r.episodes = {{0, 0, 250, -2.49, 0.7071067811865476}, {1, 250, 3, 1.0, 0.0}};
  r.occupancy = {{0, -1, 7, 0}, {0, 0, 0, 0}, {1, 3, 1LL << 40, 2}};
  r.phase_rewards = {{-1, 0.0, 250}, {17, 2.5, 1000}};
  r.reports = {{250, {{"", {"steps"}, {"250"}}, {"options", {"event", "x"}, {"\"a,\"\"b\"\"\",", ",0.5"}}}},
               {1234, {{"empty", {}, {}}}},
               {1500, {}}};
  return r;
}

/// `record` with `bytes` written at `offset` and its checksum made to match again.
std::string resealed(std::string record, std::size_t offset, const std::string& bytes) {
  record.replace(offset, bytes.size(), bytes);
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < record.size() - 8; ++i) {
    h ^= static_cast<unsigned char>(record[i]);
    h *= 0x100000001b3ULL;
  }
  std::memcpy(record.data() + record.size() - 8, &h, 8);
  return record;
}

std::string decode_failure(std::string_view bytes, std::string_view variant, std::uint64_t seed) {
  try {
    static_cast<void>(decode_run(bytes, variant, seed, ""));
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "decoded";
}

TEST(RunRecord, ReadsBackEveryFieldBitForBit) {
  const run_result r = awkward_result();
  const std::string bytes = encode_run(r, "base", "");
  expect_identical(decode_run(bytes, "base", 3, ""), r);
  EXPECT_EQ(encode_run(decode_run(bytes, "base", 3, ""), "base", ""), bytes);

  const imrl::runtime::manifest m = resolve_linked(faulty_manifest(nlohmann::json::object()), "unused");
  const run_result trained = run_one(m.variants[0], m.root_seed, 1);
  ASSERT_TRUE(trained.ok) << trained.error;
  ASSERT_FALSE(trained.intrinsic.empty());
  ASSERT_FALSE(trained.evaluation.empty());
  ASSERT_FALSE(trained.reports.empty());
  expect_identical(decode_run(encode_run(trained, "base", "f1"), "base", 1, "f1"), trained);
}

TEST(RunRecord, RefusesDamageSayingWhat) {
  const std::string bytes = encode_run(awkward_result(), "base", "");
  EXPECT_EQ(decode_failure("", "base", 3), "it is too short to be a record");
  EXPECT_EQ(decode_failure(bytes.substr(0, bytes.size() / 2), "base", 3), "its checksum does not match its contents");
  std::string flipped = bytes;
  flipped[40] = static_cast<char>(flipped[40] ^ 1);
  EXPECT_EQ(decode_failure(flipped, "base", 3), "its checksum does not match its contents");
  EXPECT_EQ(decode_failure(bytes, "base", 4), "it records variant base seed 3, not variant base seed 4");
  EXPECT_EQ(decode_failure(bytes, "other", 3), "it records variant base seed 3, not variant other seed 3");
  // Layout: 8-byte length and "imrl-run", then the 8-byte format number.
  std::string format_one(8, '\0');
  format_one[0] = 1;
  EXPECT_EQ(decode_failure(resealed(bytes, 16, format_one), "base", 3),
            "it has record format 1, and this imrl reads format 6");
  EXPECT_EQ(decode_failure(resealed(bytes, 8, "IMRL-RUN"), "base", 3), "it is not a run record");
  // A count claiming more rows than the record holds never allocates them.
  const std::string huge(8, '\xff');
  EXPECT_EQ(decode_failure(resealed(bytes, 24, huge), "base", 3), "it ends early");
}

class RunStore : public imrl::test::scratch_test {};

TEST_F(RunStore, SavesLoadsAndCountsRecords) {
  const fs::path dir = root_ / "run";
  const imrl::runtime::manifest m =
      resolve_linked(faulty_manifest({{"quiet", {{"motivation", nlohmann::json::array()}}}}), dir);
  const run_store store = run_store::create(dir, m, "imrl run faulty.json", "2026-01-31T12:00:00Z");
  EXPECT_TRUE(fs::is_regular_file(dir / ".imrl" / "sweep.json"));
  EXPECT_EQ(run_store::saved_runs(dir), 0U);
  EXPECT_EQ(run_store::saved_runs(root_ / "elsewhere"), std::nullopt);
  EXPECT_EQ(store.command(), "imrl run faulty.json");
  EXPECT_EQ(store.started_at(), "2026-01-31T12:00:00Z");
  EXPECT_TRUE(store.resumed_at().empty());

  run_result r = awkward_result();
  r.variant_index = 1;
  r.seed = 1;
  EXPECT_FALSE(store.holds(m, 1, 1));
  EXPECT_EQ(store.load(m, 1, 1), std::nullopt);
  store.save(m, r);
  EXPECT_TRUE(store.holds(m, 1, 1));
  EXPECT_FALSE(store.holds(m, 0, 1));
  EXPECT_TRUE(fs::is_regular_file(dir / ".imrl" / "runs" / "quiet" / "1.run"));
  expect_identical(*store.load(m, 1, 1), r);
  EXPECT_EQ(run_store::saved_runs(dir), 1U);

  // Nothing but the complete record is left in the folder.
  for (const auto& item : fs::recursive_directory_iterator(dir))
    EXPECT_EQ(item.path().filename().string().find(".tmp"), std::string::npos) << item.path();
}

TEST_F(RunStore, SavesEachRecordPackedAndReadsItBackBitForBit) {
  const fs::path dir = root_ / "run";
  const imrl::runtime::manifest m = resolve_linked(faulty_manifest(nlohmann::json::object()), dir);
  const run_store store = run_store::create(dir, m, "c", "t");
  run_result trained = run_one(m.variants[0], m.root_seed, 0);
  ASSERT_TRUE(trained.ok) << trained.error;
  store.save(m, trained);
  const std::string saved = read_file(dir / ".imrl" / "runs" / "base" / "0.run");
  const std::string record = encode_run(trained, "base", store.fingerprint(m, 0, 0));
  EXPECT_TRUE(saved.starts_with("imrl-rz1"));
  EXPECT_EQ(saved, imrl::runtime::pack_record(record));
  EXPECT_LT(saved.size(), record.size() / 2) << "a trained run's record packs to a fraction of its size";
  const auto loaded = store.load(m, 0, 0);
  ASSERT_TRUE(loaded.has_value());
  expect_identical(*loaded, trained);
  // Packed bytes that are damaged are refused, whichever byte it is.
  std::string flipped = saved;
  flipped[saved.size() / 2] = static_cast<char>(flipped[saved.size() / 2] ^ 0x10);
  EXPECT_THROW(static_cast<void>(decode_run(flipped, "base", 0, store.fingerprint(m, 0, 0))), std::runtime_error);
}

TEST_F(RunStore, ADamagedRecordIsAnErrorNamingItsFile) {
  const fs::path dir = root_ / "run";
  const imrl::runtime::manifest m = resolve_linked(faulty_manifest(nlohmann::json::object()), dir);
  const run_store store = run_store::create(dir, m, "c", "t");
  run_result r = awkward_result();
  r.seed = 0;
  store.save(m, r);
  const fs::path record = dir / ".imrl" / "runs" / "base" / "0.run";
  fs::resize_file(record, 20);
  try {
    static_cast<void>(store.load(m, 0, 0));
    FAIL() << "a damaged record loaded";
  } catch (const user_error& e) {
    EXPECT_EQ(e.id(), "run.damaged_record");
    EXPECT_EQ(std::string(e.what()), "[imrl.run.damaged_record] the record of variant base seed 0 (" + record.string() +
                                         ") cannot be read back: its packed contents are damaged; delete it, and "
                                         "--resume runs that run again");
  }
}

/// The id and message of the error that loading variant 0's seed 0 from `store` gives.
std::string load_failure(const run_store& store, const imrl::runtime::manifest& m) {
  try {
    static_cast<void>(store.load(m, 0, 0));
  } catch (const user_error& e) {
    return e.what();
  }
  return "it loaded";
}

TEST_F(RunStore, ARecordThatIsNoRegularFileIsADamagedRecordNamingIt) {
  const fs::path dir = root_ / "run";
  const imrl::runtime::manifest m = resolve_linked(faulty_manifest(nlohmann::json::object()), dir);
  const run_store store = run_store::create(dir, m, "c", "t");
  const fs::path record = dir / ".imrl" / "runs" / "base" / "0.run";
  const auto damaged = [&](const std::string& reason) {
    return "[imrl.run.damaged_record] the record of variant base seed 0 (" + record.string() +
           ") cannot be read back: " + reason + "; delete it, and --resume runs that run again";
  };
  // A FIFO without a writer would block the reader forever.
  ASSERT_EQ(::mkfifo(record.c_str(), 0600), 0);
  EXPECT_TRUE(store.holds(m, 0, 0));
  EXPECT_EQ(load_failure(store, m), damaged("it is a FIFO, not a file"));
  fs::remove(record);
  // A link to /dev/zero would be read until memory runs out.
  fs::create_symlink("/dev/zero", record);
  EXPECT_EQ(load_failure(store, m), damaged("it is a symbolic link, not a file"));
  fs::remove(record);
  // A link to a whole record is not read either: the store holds only the files it wrote.
  run_result r = awkward_result();
  r.seed = 1;
  store.save(m, r);
  fs::create_symlink(dir / ".imrl" / "runs" / "base" / "1.run", record);
  EXPECT_EQ(load_failure(store, m), damaged("it is a symbolic link, not a file"));
  fs::remove(record);
  fs::create_symlink(root_ / "nowhere", record);
  EXPECT_TRUE(store.holds(m, 0, 0));
  EXPECT_EQ(load_failure(store, m), damaged("it is a symbolic link, not a file"));
  fs::remove(record);
  fs::create_directory(record);
  EXPECT_EQ(load_failure(store, m), damaged("it is a folder, not a file"));
}

TEST_F(RunStore, AStoreFolderThatIsASymbolicLinkIsRefusedNotWrittenThrough) {
  const fs::path dir = root_ / "run";
  const imrl::runtime::manifest m = resolve_linked(faulty_manifest(nlohmann::json::object()), dir);
  static_cast<void>(run_store::create(dir, m, "c", "t"));
  const fs::path elsewhere = folder("elsewhere");
  const fs::path variant = dir / ".imrl" / "runs" / "base";
  fs::remove_all(variant);
  fs::create_directory_symlink(elsewhere, variant);
  const std::string refusal = "[imrl.run.linked_store] " + variant.string() +
                              " is a symbolic link: imrl writes the runs of " + dir.string() +
                              " only into folders of its own, never through a link; remove the link (--force "
                              "starts the sweep over)";
  try {
    static_cast<void>(run_store::resume(dir, m, "2026-02-01T00:00:00Z"));
    FAIL() << "resumed through a linked store folder";
  } catch (const user_error& e) {
    EXPECT_EQ(std::string(e.what()), refusal);
  }
  try {
    static_cast<void>(run_store::join(dir, m, {0, 1}, "c", "t"));
    FAIL() << "a shard joined through a linked store folder";
  } catch (const user_error& e) {
    EXPECT_EQ(std::string(e.what()), refusal);
  }
  EXPECT_TRUE(fs::is_empty(elsewhere));
  // Starting over replaces the link with a folder of the store's own.
  const run_store again = run_store::create(dir, m, "c", "t");
  EXPECT_FALSE(fs::is_symlink(variant));
  EXPECT_TRUE(fs::is_directory(variant));
  EXPECT_TRUE(fs::is_empty(elsewhere));
}

TEST_F(RunStore, StartingOverRemovesTheEarlierSweepAndNothingElse) {
  const fs::path dir = root_ / "run";
  const imrl::runtime::manifest m = resolve_linked(faulty_manifest(nlohmann::json::object()), dir);
  {
    const run_store first = run_store::create(dir, m, "c", "t");
    run_result r = awkward_result();
    r.seed = 0;
    first.save(m, r);
  }
  for (const char* file : run_directory_files) write_file(dir / file, "old\n");
  // The earlier sweep's provenance names the learner's reports it wrote.
  write_file(dir / "provenance.json", R"({"learner_reports": ["learner.csv", "learner_options.csv"]})");
  const std::vector<fs::path> earlier{dir / "comparison.md", dir / "comparison.json",
                                      dir / "figures" / "fig3-steps-to-event.png",
                                      dir / "figures" / "compare-occupancy-station.svg",
                                      dir / "learner.csv",
                                      dir / "learner_options.csv",
                                      dir / ".summary.json.tmp-4242-0"};
  fs::create_directories(dir / "figures");
  for (const fs::path& file : earlier) write_file(file, "old\n");
  write_file(dir / "notes.txt", "mine\n");
  write_file(dir / "learner_notes.txt", "mine\n");
  write_file(dir / "figures" / "sketch.png", "mine\n");
  const run_store again = run_store::create(dir, m, "c", "t");
  EXPECT_EQ(run_store::saved_runs(dir), 0U);
  for (const char* file : run_directory_files) EXPECT_FALSE(fs::exists(dir / file)) << file;
  for (const fs::path& file : earlier) EXPECT_FALSE(fs::exists(file)) << file;
  EXPECT_EQ(read_file(dir / "notes.txt"), "mine\n");
  EXPECT_EQ(read_file(dir / "learner_notes.txt"), "mine\n");
  EXPECT_EQ(read_file(dir / "figures" / "sketch.png"), "mine\n");
}

TEST_F(RunStore, StartingOverKeepsAFileNamedLikeALearnerReportThatTheEarlierSweepDidNotWrite) {
  const fs::path dir = root_ / "run";
  const imrl::runtime::manifest m = resolve_linked(faulty_manifest(nlohmann::json::object()), dir);
  static_cast<void>(run_store::create(dir, m, "c", "t"));
  write_file(dir / "provenance.json", R"({"learner_reports": ["learner.csv", "../outside.csv", "notes.txt"]})");
  write_file(dir / "learner.csv", "old\n");
  write_file(dir / "learner_budget.csv", "mine\n");
  write_file(dir / "notes.txt", "mine\n");
  write_file(root_ / "outside.csv", "mine\n");
  static_cast<void>(run_store::create(dir, m, "c", "t"));
  EXPECT_FALSE(fs::exists(dir / "learner.csv"));
  // A name that is not a learner report's, or a path, in a damaged provenance.json is not removed.
  EXPECT_EQ(read_file(dir / "learner_budget.csv"), "mine\n");
  EXPECT_EQ(read_file(dir / "notes.txt"), "mine\n");
  EXPECT_EQ(read_file(root_ / "outside.csv"), "mine\n");
}

TEST_F(RunStore, StartingOverRemovesNothingThroughALinkedFiguresFolderOrAResultFileThatIsALink) {
  const fs::path dir = root_ / "run";
  const imrl::runtime::manifest m = resolve_linked(faulty_manifest(nlohmann::json::object()), dir);
  static_cast<void>(run_store::create(dir, m, "c", "t"));
  const fs::path drawings = folder("drawings");
  for (const char* file : {"fig3-steps-to-event.png", "compare-occupancy-station.svg", "figure.png"})
    write_file(drawings / file, "mine\n");
  fs::create_directory_symlink(drawings, dir / "figures");
  write_file(root_ / "my-summary.json", "mine\n");
  fs::create_symlink(root_ / "my-summary.json", dir / "comparison.json");
  static_cast<void>(run_store::create(dir, m, "c", "t"));
  for (const char* file : {"fig3-steps-to-event.png", "compare-occupancy-station.svg", "figure.png"})
    EXPECT_EQ(read_file(drawings / file), "mine\n") << file;
  EXPECT_TRUE(fs::is_symlink(dir / "figures"));
  EXPECT_EQ(read_file(root_ / "my-summary.json"), "mine\n");
  // In a figures folder of its own, a figure of the user's whose name starts like the scripts' stays.
  fs::remove(dir / "figures");
  fs::create_directory(dir / "figures");
  write_file(dir / "figures" / "fig3-steps-to-event.svg", "old\n");
  write_file(dir / "figures" / "fig-sketch.png", "mine\n");
  static_cast<void>(run_store::create(dir, m, "c", "t"));
  EXPECT_FALSE(fs::exists(dir / "figures" / "fig3-steps-to-event.svg"));
  EXPECT_EQ(read_file(dir / "figures" / "fig-sketch.png"), "mine\n");
}

TEST_F(RunStore, ResumingRemovesTheTemporaryFilesOfAKilledWriter) {
  const fs::path dir = root_ / "run";
  const imrl::runtime::manifest m = resolve_linked(faulty_manifest(nlohmann::json::object()), dir);
  static_cast<void>(run_store::create(dir, m, "c", "t"));
  const fs::path stale = dir / ".episodes.csv.tmp-4242-3";
  write_file(stale, "half a fi");
  write_file(dir / ".notes", "mine\n");
  static_cast<void>(run_store::resume(dir, m, "2026-02-01T00:00:00Z"));
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_EQ(read_file(dir / ".notes"), "mine\n");
}

TEST_F(RunStore, TemporaryFilesAreRemovedOnlyWhereImrlWritesThemAndForTheFilesItWrites) {
  const fs::path dir = root_ / "run";
  const imrl::runtime::manifest m = resolve_linked(faulty_manifest(nlohmann::json::object()), dir);
  static_cast<void>(run_store::create(dir, m, "c", "t"));
  const std::vector<fs::path> stale{dir / ".runs.csv.tmp-4242-0", dir / ".learner_options.csv.tmp-4242-1",
                                    dir / ".imrl" / ".sweep.json.tmp-4242-2",
                                    dir / ".imrl" / "runs" / "base" / ".3.run.tmp-4242-3"};
  fs::create_directories(dir / ".git");
  fs::create_directories(dir / "notes");
  const std::vector<fs::path> mine{dir / ".git" / ".index.tmp-9", dir / ".git" / ".runs.csv.tmp-1-2",
                                   dir / "notes" / ".summary.json.tmp-4242-0", dir / ".notes.txt.tmp-4242-0",
                                   dir / ".runs.csv.tmp-later"};
  const auto write_all = [&] {
    for (const fs::path& file : stale) write_file(file, "half a fi");
    for (const fs::path& file : mine) write_file(file, "mine\n");
  };
  write_all();
  static_cast<void>(run_store::resume(dir, m, "2026-02-01T00:00:00Z"));
  for (const fs::path& file : stale) EXPECT_FALSE(fs::exists(file)) << file;
  for (const fs::path& file : mine) EXPECT_EQ(read_file(file), "mine\n") << file;
  write_all();
  static_cast<void>(run_store::create(dir, m, "c", "t"));
  for (const fs::path& file : stale) EXPECT_FALSE(fs::exists(file)) << file;
  for (const fs::path& file : mine) EXPECT_EQ(read_file(file), "mine\n") << file;
}

std::string resume_failure(const fs::path& dir, const imrl::runtime::manifest& m) {
  try {
    static_cast<void>(run_store::resume(dir, m, "2026-02-01T00:00:00Z"));
  } catch (const user_error& e) {
    return e.what();
  }
  return "resumed";
}

TEST_F(RunStore, ResumeRefusesAnotherManifestNamingEachValue) {
  const fs::path dir = root_ / "run";
  nlohmann::json doc = faulty_manifest(nlohmann::json::object());
  const imrl::runtime::manifest m = resolve_linked(doc, dir);
  static_cast<void>(run_store::create(dir, m, "imrl run faulty.json", "2026-01-31T12:00:00Z"));

  // The output folder may differ (the directory was moved); nothing else may.
  const run_store same = run_store::resume(dir, resolve_linked(doc, root_ / "moved"), "2026-02-01T00:00:00Z");
  EXPECT_EQ(same.command(), "imrl run faulty.json");
  EXPECT_EQ(same.started_at(), "2026-01-31T12:00:00Z");
  EXPECT_EQ(same.resumed_at(), std::vector<std::string>{"2026-02-01T00:00:00Z"});

  nlohmann::json other = doc;
  other["steps"] = 3000;
  other["learner"]["params"]["alpha"] = 0.05;
  other["motivation"] = nlohmann::json::array();
  const std::string changed = resume_failure(dir, resolve_linked(other, dir));
  const std::string head = "[imrl.run.resume_mismatch] cannot resume " + dir.string() +
                           ": its sweep was started with other values (/learner/params/alpha: 0.2 in the run "
                           "directory, 0.05 in this manifest; /motivation/0: {";
  EXPECT_TRUE(changed.starts_with(head)) << changed;
  EXPECT_NE(changed.find("... in the run directory, absent in this manifest; /steps: 2000 in the run directory, 3000 "
                         "in this manifest); resume it with the manifest and --set/--seeds options it was started "
                         "with, or start it over with --force"),
            std::string::npos)
      << changed;

  nlohmann::json more_seeds = doc;
  more_seeds["seeds"] = {{"list", {0, 1, 5}}, {"root", 11}};
  const std::string seeds = resume_failure(dir, resolve_linked(more_seeds, dir));
  EXPECT_NE(seeds.find("/seeds/count: 2 in the run directory, absent in this manifest"), std::string::npos) << seeds;
  EXPECT_NE(seeds.find("/seeds/list: absent in the run directory, [0,1,5] in this manifest"), std::string::npos) << seeds;
}

/// `sweep` (a sweep.json) with the fingerprint of what it holds, as a sweep with those values
/// would have written it.
nlohmann::json refingerprinted(nlohmann::json sweep) {
  nlohmann::json manifest = sweep["manifest"];
  manifest.erase("output");
  sweep["fingerprint"] = sha256_hex(nlohmann::json{{"manifest", manifest}, {"plugins", sweep["plugins"]}}.dump());
  return sweep;
}

TEST_F(RunStore, ResumeRefusesAPluginWhoseFileChanged) {
  const fs::path dir = root_ / "run";
  const imrl::runtime::manifest m = resolve_linked(faulty_manifest(nlohmann::json::object()), dir);
  static_cast<void>(run_store::create(dir, m, "c", "t"));
  auto sweep = nlohmann::json::parse(read_file(dir / ".imrl" / "sweep.json"));
  sweep["plugins"]["test/faulty-world-v1"]["sha256"] = "0123abcd";
  sweep["plugins"]["imrl/q-learning-v1"]["version"] = "0.9.0";
  write_file(dir / ".imrl" / "sweep.json", refingerprinted(sweep).dump());
  EXPECT_EQ(resume_failure(dir, m),
            "[imrl.run.resume_mismatch] cannot resume " + dir.string() +
                ": its sweep was started with other values (plugin imrl/q-learning-v1 version: \"0.9.0\" in the run "
                "directory, \"1.0.0\" in this manifest; plugin test/faulty-world-v1 sha256: \"0123abcd\" in the run "
                "directory, \"\" in this manifest); resume it with the manifest and --set/--seeds options it was "
                "started with, or start it over with --force");
}

TEST_F(RunStore, ResumeNeedsAStoreThatCanBeRead) {
  const fs::path dir = root_ / "run";
  const imrl::runtime::manifest m = resolve_linked(faulty_manifest(nlohmann::json::object()), dir);
  EXPECT_EQ(resume_failure(dir, m), "[imrl.run.not_resumable] nothing to resume in " + dir.string() +
                                        ": it holds no sweep state (.imrl/sweep.json); run without --resume to "
                                        "start the sweep there");
  static_cast<void>(run_store::create(dir, m, "c", "t"));
  write_file(dir / ".imrl" / "sweep.json", "{\"format\": 1, \"manifest\": ");
  EXPECT_EQ(resume_failure(dir, m), "[imrl.run.not_resumable] cannot resume " + dir.string() + ": its sweep state " +
                                        (dir / ".imrl" / "sweep.json").string() +
                                        " is damaged or from another version of imrl; start the sweep over with "
                                        "--force");
}

TEST_F(RunStore, ARecordOfAnotherSweepIsRefusedNamingTheRunAndBothFingerprints) {
  // What two sweeps writing into one directory left: a sweep.json of one, records of the other.
  nlohmann::json doc = faulty_manifest(nlohmann::json::object());
  const fs::path ours = root_ / "ours", theirs = root_ / "theirs";
  const imrl::runtime::manifest m = resolve_linked(doc, ours);
  doc["steps"] = 3000;
  const imrl::runtime::manifest other = resolve_linked(doc, theirs);
  const run_store store = run_store::create(ours, m, "c", "t");
  const run_store their_store = run_store::create(theirs, other, "c", "t");
  run_result r = awkward_result();
  r.seed = 0;
  their_store.save(other, r);
  fs::copy_file(theirs / ".imrl" / "runs" / "base" / "0.run", ours / ".imrl" / "runs" / "base" / "0.run");
  const std::string expected = store.fingerprint(m, 0, 0), found = their_store.fingerprint(other, 0, 0);
  ASSERT_NE(expected, found);
  EXPECT_EQ(expected.size(), 64U);
  EXPECT_TRUE(store.holds(m, 0, 0));
  EXPECT_EQ(load_failure(store, m),
            "[imrl.run.foreign_record] the record of variant base seed 0 (" +
                (ours / ".imrl" / "runs" / "base" / "0.run").string() +
                ") is not this sweep's: it was saved for a run with fingerprint " + found.substr(0, 16) +
                ", and this sweep's variant base seed 0 has fingerprint " + expected.substr(0, 16) +
                " (another manifest, --set, or plugin files); delete it, and --resume runs that run again");
  // The same run in a sweep with more seeds, or in a directory moved elsewhere, is the same run.
  doc["steps"] = 2000;
  doc["seeds"]["count"] = 5;
  const imrl::runtime::manifest more_seeds = resolve_linked(doc, root_ / "elsewhere");
  const run_store wider = run_store::create(root_ / "wider", more_seeds, "c", "t");
  EXPECT_EQ(wider.fingerprint(more_seeds, 0, 0), expected);
  EXPECT_NE(wider.fingerprint(more_seeds, 0, 1), expected);
}

TEST_F(RunStore, ASweepJsonChangedByHandIsRefusedByResumeShardsAndReaders) {
  const fs::path dir = root_ / "run";
  const imrl::runtime::manifest m = resolve_linked(faulty_manifest(nlohmann::json::object()), dir);
  static_cast<void>(run_store::create(dir, m, "c", "t"));
  const fs::path file = dir / ".imrl" / "sweep.json";
  auto sweep = nlohmann::json::parse(read_file(file));
  const std::string written_with = sweep["fingerprint"].get<std::string>();
  sweep["manifest"]["steps"] = 60000;
  write_file(file, sweep.dump(2));
  const std::string held = refingerprinted(sweep)["fingerprint"].get<std::string>();
  const std::string refusal = "[imrl.run.edited_sweep] " + file.string() +
                              " was changed after imrl wrote it: its manifest and plugins have fingerprint " +
                              held.substr(0, 16) + ", and it records " + written_with.substr(0, 16) +
                              ", so it no longer describes the sweep that saved the runs; restore the file, or "
                              "start the sweep over with --force";
  EXPECT_EQ(resume_failure(dir, m), refusal);
  const auto failure = [](const auto& step) {
    try {
      step();
    } catch (const user_error& e) {
      return std::string(e.what());
    }
    return std::string("taken");
  };
  EXPECT_EQ(failure([&] { static_cast<void>(run_store::open(dir, m)); }), refusal);
  EXPECT_EQ(failure([&] { static_cast<void>(run_store::recorded_sweep(dir)); }), refusal);
  EXPECT_EQ(failure([&] { static_cast<void>(run_store::join(dir, m, {0, 2}, "c", "t")); }), refusal);
  // A sweep.json without a fingerprint is just as unknown.
  sweep.erase("fingerprint");
  write_file(file, sweep.dump(2));
  EXPECT_NE(resume_failure(dir, m).find(", and it records none, so"), std::string::npos);
  // One written by an imrl of sweep format 1, before fingerprints, is another version's, as before.
  sweep = refingerprinted(sweep);
  sweep["format"] = 1;
  write_file(file, sweep.dump(2));
  EXPECT_EQ(resume_failure(dir, m), "[imrl.run.not_resumable] cannot resume " + dir.string() + ": its sweep state " +
                                        file.string() +
                                        " is damaged or from another version of imrl; start the sweep over with "
                                        "--force");
}

/// The message of the error that taking `dir`'s lock `how` gives, or "taken".
std::string lock_failure(const fs::path& dir, run_directory_lock::sharing how) {
  try {
    static_cast<void>(run_directory_lock::take(dir, how, "the second"));
  } catch (const user_error& e) {
    return e.what();
  }
  return "taken";
}

std::string this_host() {
  char name[256] = {};
  ::gethostname(name, sizeof name - 1);
  return name;
}

TEST_F(RunStore, ARunDirectoryIsLockedToOneSweepOrTheShardsOfOneNamingTheHolder) {
  using sharing = run_directory_lock::sharing;
  const fs::path dir = root_ / "run";
  const std::string holder = fmt::format("process {} on {}", ::getpid(), this_host());
  {
    const run_directory_lock sweep = run_directory_lock::take(dir, sharing::alone, "imrl run");
    ASSERT_TRUE(sweep.unsupported().empty()) << sweep.unsupported();
    EXPECT_TRUE(fs::is_regular_file(dir / ".imrl" / "lock"));
    EXPECT_EQ(lock_failure(dir, sharing::alone),
              "[imrl.run.locked] the run directory " + dir.string() + " is being written by " + holder +
                  " (imrl run): one sweep writes into a run directory at a time (the shards of one sweep together); "
                  "wait until it ends, or give this sweep another --out");
    EXPECT_EQ(lock_failure(dir, sharing::with_shards),
              "[imrl.run.locked] the run directory " + dir.string() + " is being written by " + holder +
                  " (imrl run): only the shards of one sweep write into a run directory together; wait until it "
                  "ends, or give this sweep another --out");
    // Starting the sweep over keeps the lock file, and the lock with it.
    const imrl::runtime::manifest m = resolve_linked(faulty_manifest(nlohmann::json::object()), dir);
    static_cast<void>(run_store::create(dir, m, "c", "t"));
    EXPECT_NE(lock_failure(dir, sharing::alone), "taken");
  }
  // Released with its holder; the shards of a sweep hold it together, and keep a sweep out.
  const run_directory_lock first = run_directory_lock::take(dir, sharing::with_shards, "imrl run --shard 0/2");
  const run_directory_lock second = run_directory_lock::take(dir, sharing::with_shards, "imrl run --shard 1/2");
  EXPECT_EQ(lock_failure(dir, sharing::alone),
            "[imrl.run.locked] the run directory " + dir.string() + " is being written by " + holder +
                " (imrl run --shard 1/2): one sweep writes into a run directory at a time (the shards of one sweep "
                "together); wait until it ends, or give this sweep another --out");
  // A lock file that is no file is refused, not waited on.
  const fs::path other = root_ / "other";
  fs::create_directories(other / ".imrl");
  ASSERT_EQ(::mkfifo((other / ".imrl" / "lock").c_str(), 0600), 0);
  EXPECT_EQ(lock_failure(other, sharing::alone), "[imrl.io.write] cannot lock the run directory " + other.string() +
                                                     ": " + (other / ".imrl" / "lock").string() +
                                                     ": it is a FIFO, not a file");
}

TEST_F(RunStore, WritesAtomicallyOverAnOldFile) {
  const fs::path file = path("out/a.txt");
  write_file_atomically(file, "first\n");
  write_file_atomically(file, "second\n");
  EXPECT_EQ(read_file(file), "second\n");
  std::size_t files = 0;
  for (const auto& item : fs::directory_iterator(file.parent_path())) {
    ++files;
    EXPECT_EQ(item.path(), file);
  }
  EXPECT_EQ(files, 1U);
  try {
    write_file_atomically(root_ / "missing" / "a.txt", "x");
    FAIL() << "wrote into a folder that does not exist";
  } catch (const user_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "[imrl.io.write] cannot write " + (root_ / "missing" / "a.txt").string() + ": No such file or directory");
  }
}

TEST_F(RunStore, AFileThatManyWritersRaceToCreateGoesToOneOfThemWhole) {
  const fs::path file = path("out/sweep.json");
  constexpr int writers = 8;
  std::vector<int> created(writers, 0);
  {
    std::vector<std::jthread> racing;
    for (int w = 0; w < writers; ++w)
      racing.emplace_back([&, w] {
        const std::string contents(std::size_t{1} << 16, static_cast<char>('a' + w));
        created[static_cast<std::size_t>(w)] = create_file_atomically(file, contents) ? 1 : 0;
      });
  }
  EXPECT_EQ(std::count(created.begin(), created.end(), 1), 1);
  const std::string contents = read_file(file);
  ASSERT_EQ(contents.size(), std::size_t{1} << 16);
  const auto winner = static_cast<char>('a' + (std::find(created.begin(), created.end(), 1) - created.begin()));
  EXPECT_EQ(contents, std::string(std::size_t{1} << 16, winner));
  EXPECT_FALSE(create_file_atomically(file, "late\n"));
  EXPECT_EQ(read_file(file), contents);
  for (const auto& item : fs::directory_iterator(file.parent_path())) EXPECT_EQ(item.path(), file);
}

TEST_F(RunStore, ARunSavedTwiceKeepsItsFirstRecord) {
  const fs::path dir = root_ / "run";
  const imrl::runtime::manifest m = resolve_linked(faulty_manifest(nlohmann::json::object()), dir);
  const run_store store = run_store::join(dir, m, {0, 2}, "imrl run --shard 0/2", "t0");
  run_result first = awkward_result();
  first.seed = 1;
  store.save(m, first);
  run_result again = first;
  again.seconds = 99.0; // the same run finished a second time, by a requeued task
  store.save(m, again);
  expect_identical(*store.load(m, 0, 1), first);
}

TEST_F(RunStore, ShardsJoinTheSweepTheFirstOneRecordedAndRefuseAnother) {
  const fs::path dir = root_ / "run";
  const imrl::runtime::manifest m = resolve_linked(faulty_manifest(nlohmann::json::object()), dir);
  static_cast<void>(run_store::join(dir, m, {1, 3}, "shard 1", "t1"));
  static_cast<void>(run_store::join(dir, m, {0, 3}, "shard 0", "t0"));
  const run_store opened = run_store::open(dir, m);
  EXPECT_EQ(opened.shard_count(), 3U);
  EXPECT_EQ(opened.command(), "shard 1");
  ASSERT_EQ(opened.shards().size(), 2U);
  EXPECT_EQ(opened.shards()[0]["command"], "shard 0");
  EXPECT_EQ(opened.shards()[1]["started_at"], nlohmann::json::array({"t1"}));

  nlohmann::json other = faulty_manifest(nlohmann::json::object());
  other["steps"] = 999;
  const imrl::runtime::manifest changed = resolve_linked(other, dir);
  try {
    static_cast<void>(run_store::join(dir, changed, {2, 3}, "shard 2", "t2"));
    FAIL() << "a shard of another sweep joined";
  } catch (const user_error& e) {
    EXPECT_EQ(e.id(), "shard.mismatch");
    EXPECT_NE(std::string(e.what()).find("/steps: "), std::string::npos) << e.what();
  }
  try {
    static_cast<void>(run_store::join(dir, m, {0, 2}, "shard 0 of 2", "t3"));
    FAIL() << "a shard of another split joined";
  } catch (const user_error& e) {
    EXPECT_EQ(e.id(), "shard.count_mismatch");
  }
}

} // namespace
