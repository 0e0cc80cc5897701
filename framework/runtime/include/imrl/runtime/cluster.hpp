#pragma once
/// One sweep split between many processes, on one machine or many sharing a file system: shards
/// (`imrl run --shard K/N`) save their runs into one run directory's store, and the result files
/// are gathered from it once every run is there (`imrl gather`), byte-identical to those of one
/// process. `imrl submit` runs the shards as a Slurm job array, with the gathering as a job that
/// depends on it.

#include <imrl/runtime/errors.hpp>
#include <imrl/runtime/manifest.hpp>
#include <imrl/runtime/run_store.hpp>
#include <imrl/runtime/runner.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace imrl::runtime {

/// Reads an environment variable: nullptr when it is not set.
using environment_lookup = std::function<const char*(const char*)>;

/// The shard that `text` names: "K/N" (0 <= K < N), or "auto": K and N from a Slurm array task
/// (SLURM_ARRAY_TASK_ID, and IMRL_SHARD_COUNT when set, else SLURM_ARRAY_TASK_COUNT), else from a
/// task of srun (SLURM_PROCID, SLURM_NTASKS). Throws user_error "shard.invalid" saying what is
/// wrong and what is expected.
[[nodiscard]] shard parse_shard(std::string_view text, const environment_lookup& environment);

/// Refuses (user_error "shard.invalid") shard `part`, given as `text`, of a sweep of `runs` runs
/// when the sweep has fewer runs than shards: a shard without runs has nothing to do, and every
/// shard costs memory in `imrl status` and `gather`.
void check_shard_count(shard part, std::string_view text, std::size_t runs);

/// Checks the number of shards that the sweep.json `sweep` of run directory `dir` records, if
/// any, for a sweep of `runs` runs: throws user_error "run.damaged_sweep", naming the file and the
/// field, when it is not a whole number from 1 to `runs`, so that a damaged or hand-edited file
/// never divides by zero nor sizes a table by a number nobody checked.
void check_recorded_shard_count(const nlohmann::json& sweep, const std::filesystem::path& dir, std::size_t runs);

/// The manifest a run directory's sweep was run with, from its sweep.json, resolved again with
/// `resolver` (its output being `dir`), so that its runs can be read back and their result files
/// written without the manifest file or the options the sweep was started with. Throws
/// user_error "run.not_resumable" when `dir` holds no sweep, or what resolving throws.
[[nodiscard]] manifest recorded_manifest(const std::filesystem::path& dir, plugin_resolver& resolver);

/// A run of a sweep that has no record in its store, and the shard it belongs to.
struct missing_run {
  std::size_t variant_index;
  std::uint64_t seed;
  std::size_t shard;
};

/// Every run of a sweep in canonical order (variant, then seed), from the store: a run without a
/// record comes back with `missing` set, and is listed in `missing` too.
struct gathered_runs {
  std::vector<run_result> results;
  std::vector<missing_run> missing;
};
[[nodiscard]] gathered_runs gather_runs(const run_store& store, const manifest& m);

/// A run whose record cannot be read back (run_store::load threw "run.damaged_record") or is
/// another sweep's ("run.foreign_record"), with that error: survey lists it rather than stopping
/// at it, so that a status shows every run.
struct damaged_run {
  std::size_t variant_index;
  std::uint64_t seed;
  std::size_t shard;
  user_error error;
};

/// Runs done (ok), failed, damaged and missing, per variant; the shards with missing or damaged
/// runs (a damaged record is deleted and its run run again).
struct sweep_status {
  struct variant_tally {
    std::string variant;
    std::size_t ok = 0, failed = 0, damaged = 0, missing = 0;
  };
  std::vector<variant_tally> variants;
  std::vector<missing_run> missing;
  std::vector<damaged_run> damaged;
  std::size_t shard_count = 1;
  std::vector<std::size_t> incomplete_shards;
  [[nodiscard]] bool complete() const noexcept { return missing.empty() && damaged.empty(); }
};
[[nodiscard]] sweep_status survey(const run_store& store, const manifest& m);
/// `status` as JSON (imrl status --json): the counts per variant, the missing and the damaged
/// runs with their shards (a damaged one with its reason), and the incomplete shards.
[[nodiscard]] nlohmann::json to_json(const sweep_status& status, const manifest& m);

/// What `imrl submit` submits: the sweep of `manifest_file` (with `overrides` and `seeds`) into
/// `dir`, as a Slurm job array of `tasks` shards, and the gathering after it.
struct slurm_submission {
  std::filesystem::path imrl;          ///< the host binary, absolute
  std::filesystem::path manifest_file; ///< absolute
  std::filesystem::path dir;           ///< the run directory, absolute
  std::vector<std::string> overrides;  ///< --set, in order
  int seeds = 0;                       ///< --seeds, 0 for the manifest's
  std::size_t tasks = 1;
  std::string job_name;
  std::vector<std::string> sbatch_args; ///< passed to sbatch in both scripts (#SBATCH lines)
  bool plot = true;                     ///< whether the gathering draws figures and compares
};

/// The text of DIR/slurm/array.sbatch and DIR/slurm/gather.sbatch.
[[nodiscard]] std::string array_script(const slurm_submission& s);
[[nodiscard]] std::string gather_script(const slurm_submission& s);

/// `--array=` for `shards` of `tasks`: "0-3", or a list "1,3" of the given ones.
[[nodiscard]] std::string array_range(std::size_t tasks, const std::vector<std::size_t>& shards);

/// The value of `word` for a POSIX shell: itself when it needs no quoting, else single-quoted.
[[nodiscard]] std::string shell_word(const std::string& word);

} // namespace imrl::runtime
