#pragma once
/// A run's record: every field of a run_result in a compact binary form that reads back bit for
/// bit (doubles as their 64 bits), closed by a checksum. The run store keeps one file per run in
/// this form, and an isolated run sends its result to the parent process in it.

#include <imrl/runtime/runner.hpp>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace imrl::runtime {

/// The record of `r`, a run of variant `variant` whose fingerprint (run_store::fingerprint) is
/// `fingerprint`: what tells a record of this run from one of another sweep's run of the same
/// variant and seed. "" where the run is known without it (an isolated run's process reporting to
/// its parent).
[[nodiscard]] std::string encode_run(const run_result& r, std::string_view variant, std::string_view fingerprint);

/// `record` packed as the run store saves it: a magic, its size and its bytes compressed with zlib.
[[nodiscard]] std::string pack_record(std::string_view record);

/// Thrown by decode_run for a whole record of (variant, seed) whose fingerprint is not the one
/// asked for: the record of a run of another sweep, which is not damaged and must not be taken.
struct record_of_another_run : std::runtime_error {
  record_of_another_run(std::string expected_fingerprint, std::string found_fingerprint);
  std::string expected, found;
};

/// The run_result that `bytes` records, packed or not (variant_index left 0, for the caller to set). Throws
/// std::runtime_error saying what is wrong when `bytes` is not one whole record of run
/// (`variant`, `seed`): truncated, damaged, another format version, or another run's; and
/// record_of_another_run when it is one of (`variant`, `seed`) with another fingerprint than
/// `fingerprint`.
[[nodiscard]] run_result decode_run(std::string_view bytes, std::string_view variant, std::uint64_t seed,
                                    std::string_view fingerprint);

} // namespace imrl::runtime
