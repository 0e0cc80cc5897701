#pragma once
/// The per-run store of a run directory, `DIR/.imrl/`: what lets a sweep that was killed or
/// interrupted be finished without redoing, or losing, a run that had finished. It holds
///   sweep.json                  the sweep's identity: the resolved manifest, every plugin's
///                               version and file hash, the command that started the sweep, when,
///                               and when it was resumed;
///   shards/<index>.json         when the sweep is split into shards (imrl run --shard): each
///                               shard's command and start times;
///   runs/<variant>/<seed>.run   one record per finished run, ok or failed, written atomically as
///                               the run finishes: every row of the run, bit for bit, and the wall
///                               time it took.
/// The result files are written from the records once every run has one, so a resumed directory
/// is byte-identical to one written without interruption, apart from the timestamps in
/// provenance.json and the wall times in runs.csv, each of which is the time its run took when it
/// ran.

#include <imrl/runtime/manifest.hpp>
#include <imrl/runtime/runner.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace imrl::runtime {

/// The store's folder inside a run directory.
inline constexpr const char* run_store_folder = ".imrl";
/// The file in the store's folder that run_directory_lock locks.
inline constexpr const char* lock_file_name = "lock";

/// The lock that keeps a run directory to one sweep at a time: flock(2) on DIR/.imrl/lock, held
/// while this object lives. A sweep (imrl run, its --resume) and the gathering take it alone; the
/// shards of a sweep take it together, so that they run at once, while run_store::join refuses a
/// shard of another sweep by sweep.json. Without it two sweeps started into one directory both
/// ran, one's sweep.json over the other's records. Linux's NFS client (v3 with lockd, and v4),
/// GPFS, BeeGFS and Lustre mounted with -o flock lock across machines.
class run_directory_lock {
public:
  enum class sharing { alone, with_shards };

  /// Takes the lock of `dir`, creating dir, its store folder and the lock file as needed, and
  /// writes this process's id, host and `writer` ("imrl run --shard 2/4") into the lock file for
  /// whoever it refuses. Throws user_error "run.locked", naming the holder's process id and host,
  /// when another process holds it and `how` cannot share it; "run.linked_store", "io.write". On a
  /// file system that cannot lock, the lock is not held: see unsupported().
  [[nodiscard]] static run_directory_lock take(const std::filesystem::path& dir, sharing how, std::string_view writer);

  run_directory_lock(run_directory_lock&& other) noexcept;
  run_directory_lock(const run_directory_lock&) = delete;
  run_directory_lock& operator=(const run_directory_lock&) = delete;
  run_directory_lock& operator=(run_directory_lock&&) = delete;
  ~run_directory_lock();

  /// Why the file system could not lock the file (the system's reason); "" when the lock is held.
  [[nodiscard]] const std::string& unsupported() const noexcept { return unsupported_; }

private:
  explicit run_directory_lock(int fd) noexcept : fd_(fd) {}
  int fd_;
  std::string unsupported_;
};

class run_store {
public:
  /// Starts a new sweep of `m` in `dir` (created when missing): removes an earlier store there (but
  /// its lock file, which the caller holds) and the result files an earlier sweep wrote (nothing
  /// else), then writes sweep.json. Throws user_error "io.write". Like resume() and join(), it
  /// writes under the caller's run_directory_lock.
  [[nodiscard]] static run_store create(const std::filesystem::path& dir, const manifest& m, std::string command,
                                        std::string started_at);

  /// Opens the store in `dir` to finish its sweep with `m`, adding `resumed_at` to its resume
  /// times. Throws user_error "run.not_resumable" when `dir` holds no store, and
  /// "run.resume_mismatch" when m's resolved manifest (its output folder aside), or a plugin's
  /// version or file hash, differs from the store's: the message names each differing value by its
  /// JSON pointer, with the value in the store and the value in `m`.
  [[nodiscard]] static run_store resume(const std::filesystem::path& dir, const manifest& m, std::string resumed_at);

  /// Adds shard `part` of the sweep of `m` to `dir`, where other shards may be adding theirs at
  /// the same moment, from this machine or others sharing the file system: the first to come
  /// writes sweep.json (with the number of shards), each other one checks that its resolved
  /// manifest and plugins are those of sweep.json, and every shard keeps a record of its starts in
  /// shards/<index>.json. Throws user_error "shard.mismatch" (naming each differing value, as
  /// resume does), "shard.count_mismatch" or "io.write".
  [[nodiscard]] static run_store join(const std::filesystem::path& dir, const manifest& m, shard part,
                                      std::string command, std::string started_at);

  /// The sweep.json of `dir`, as written. Throws user_error "run.not_resumable" when there is none
  /// or it is damaged, and "run.edited_sweep" when its manifest or plugins are not those its
  /// fingerprint was made of (changed by hand or another program); so do resume, join and open.
  [[nodiscard]] static nlohmann::json recorded_sweep(const std::filesystem::path& dir);

  /// Opens the store in `dir` to read its runs (gathering, status), changing nothing. Throws as
  /// resume does.
  [[nodiscard]] static run_store open(const std::filesystem::path& dir, const manifest& m);

  /// The number of run records in `dir`'s store; nullopt when `dir` holds no store.
  [[nodiscard]] static std::optional<std::size_t> saved_runs(const std::filesystem::path& dir);

  [[nodiscard]] const std::filesystem::path& directory() const noexcept { return dir_; }
  /// The command that started the sweep and when (UTC, ISO 8601), and when it was resumed.
  [[nodiscard]] const std::string& command() const noexcept { return command_; }
  [[nodiscard]] const std::string& started_at() const noexcept { return started_at_; }
  [[nodiscard]] const std::vector<std::string>& resumed_at() const noexcept { return resumed_at_; }

  /// Of a store opened with open(): the number of shards the sweep was split into (1 when it was
  /// not), and the records of the shards that ran (shards/<index>.json), by index.
  [[nodiscard]] std::size_t shard_count() const noexcept { return shard_count_; }
  [[nodiscard]] const nlohmann::json& shards() const noexcept { return shards_; }

  /// True when the store has a record of run (variant `variant_index` of `m`, seed index `seed`).
  [[nodiscard]] bool holds(const manifest& m, std::size_t variant_index, std::uint64_t seed) const;

  /// The saved result of run (variant `variant_index` of `m`, seed index `seed`), or nullopt when
  /// the store has none. Throws user_error "run.damaged_record", naming the file and what is wrong
  /// with it, when the record cannot be read back whole, and "run.foreign_record", naming the run
  /// and both fingerprints, when it is the record of another sweep's run (see fingerprint()).
  [[nodiscard]] std::optional<run_result> load(const manifest& m, std::size_t variant_index, std::uint64_t seed) const;

  /// Saves `r` (a run of `m` that finished, ok or failed) atomically, with its fingerprint, unless
  /// the store holds a record of that run already, which is kept. Safe to call from several
  /// threads and processes at once. Throws user_error "io.write".
  void save(const manifest& m, const run_result& r) const;

  /// The fingerprint of run (variant `variant_index` of `m`, seed index `seed`), which its record
  /// carries: the SHA-256 (hex) of what determines the run, namely the resolved manifest (its
  /// output folder and seed list aside), the root seed, every plugin's version and file hash, the
  /// variant and the seed. load() refuses a record whose fingerprint is another
  /// ("run.foreign_record"): a record of another sweep is not this sweep's run.
  [[nodiscard]] std::string fingerprint(const manifest& m, std::size_t variant_index, std::uint64_t seed) const;

private:
  run_store(std::filesystem::path dir, std::string command, std::string started_at,
            std::vector<std::string> resumed_at, std::string shared_run_fingerprint)
      : dir_(std::move(dir)), command_(std::move(command)), started_at_(std::move(started_at)),
        resumed_at_(std::move(resumed_at)), shared_run_fingerprint_(std::move(shared_run_fingerprint)) {}
  [[nodiscard]] std::filesystem::path record_path(const manifest& m, std::size_t variant_index,
                                                  std::uint64_t seed) const;

  std::filesystem::path dir_;
  std::string command_;
  std::string started_at_;
  std::vector<std::string> resumed_at_;
  /// The digest of what every run's fingerprint shares (the manifest, root seed and plugins).
  std::string shared_run_fingerprint_;
  std::size_t shard_count_ = 1;
  nlohmann::json shards_ = nlohmann::json::array();
};

} // namespace imrl::runtime
