#include <imrl/runtime/cluster.hpp>
#include <imrl/runtime/errors.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>

namespace imrl::runtime {
namespace {

/// `text` as a count or index when it is one: decimal digits only, nothing around them.
std::optional<std::size_t> natural(std::string_view text) {
  std::size_t value = 0;
  if (text.empty() || !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return std::nullopt;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

[[noreturn]] void invalid(const std::string& what) { throw user_error("shard.invalid", what); }

shard checked(std::size_t index, std::size_t count, const std::string& origin) {
  if (count == 0) invalid(fmt::format("--shard {}: the number of shards must be at least 1", origin));
  if (index >= count)
    invalid(fmt::format("--shard {}: shard {} does not exist among {} shards, which are numbered 0 to {}", origin,
                        index, count, count - 1));
  return shard{index, count};
}

/// The shard that two environment variables name, or nullopt when the first is not set.
std::optional<shard> from_environment(const environment_lookup& environment, const char* index_name,
                                      const char* count_name) {
  const char* index = environment(index_name);
  if (index == nullptr) return std::nullopt;
  const char* count = environment(count_name);
  if (count == nullptr)
    invalid(fmt::format("--shard auto: {} is set ({}) but {} is not", index_name, index, count_name));
  const std::optional<std::size_t> k = natural(index), n = natural(count);
  if (!k || !n)
    invalid(
        fmt::format("--shard auto: {}={} and {}={} are not both whole numbers", index_name, index, count_name, count));
  return checked(*k, *n, fmt::format("auto ({}={}, {}={})", index_name, index, count_name, count));
}

} // namespace

shard parse_shard(std::string_view text, const environment_lookup& environment) {
  if (text == "auto") {
    const char* count = environment("IMRL_SHARD_COUNT") != nullptr ? "IMRL_SHARD_COUNT" : "SLURM_ARRAY_TASK_COUNT";
    if (auto s = from_environment(environment, "SLURM_ARRAY_TASK_ID", count)) return *s;
    if (auto s = from_environment(environment, "SLURM_PROCID", "SLURM_NTASKS")) return *s;
    invalid("--shard auto: neither SLURM_ARRAY_TASK_ID (a task of a Slurm job array) nor SLURM_PROCID (a task of "
            "srun) is set; outside Slurm, give the shard as --shard K/N, K from 0 to N-1");
  }
  const std::size_t slash = text.find('/');
  const std::optional<std::size_t> k = slash == std::string_view::npos ? std::nullopt : natural(text.substr(0, slash));
  const std::optional<std::size_t> n = slash == std::string_view::npos ? std::nullopt : natural(text.substr(slash + 1));
  if (!k || !n)
    invalid(fmt::format("--shard {}: expected K/N, two whole numbers with 0 <= K < N (shard K of N, for example "
                        "0/4), or auto",
                        printable(text)));
  return checked(*k, *n, std::string(text));
}

void check_shard_count(shard part, std::string_view text, std::size_t runs) {
  if (part.count > runs)
    invalid(fmt::format("--shard {}: the sweep has {} runs, so at most {} shards have runs to do", printable(text),
                        runs, runs));
}

void check_recorded_shard_count(const nlohmann::json& sweep, const std::filesystem::path& dir, std::size_t runs) {
  const auto found = sweep.find("shards");
  if (found == sweep.end()) return;
  if (!found->is_number_unsigned() || found->get<std::size_t>() < 1 || found->get<std::size_t>() > runs)
    throw user_error("run.damaged_sweep",
                     fmt::format("{} is damaged: /shards: expected a whole number from 1 to {} (the sweep's runs), "
                                 "found {}; restore the file, or start the sweep over with --force",
                                 (dir / run_store_folder / "sweep.json").string(), runs, found->dump()));
}

std::string shell_word(const std::string& word) {
  const bool plain = !word.empty() && std::all_of(word.begin(), word.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 ||
           std::string_view("_-./:=,+@%").find(c) != std::string_view::npos;
  });
  if (plain) return word;
  std::string quoted = "'";
  for (char c : word)
    quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

} // namespace imrl::runtime
