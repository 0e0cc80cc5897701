#pragma once
/// The experiment manifest: one JSON file describing environment, learner, motivation signals, run
/// length, seeds, evaluation, output and named variants (RFC 7386 merge patches over the base).
/// Everything is validated against the plugins' schemas before anything runs.

#include <imrl/policy.hpp>
#include <imrl/runtime/combination.hpp>
#include <imrl/runtime/errors.hpp>
#include <imrl/runtime/resolver.hpp>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace imrl::runtime {

/// The manifest text and where it came from, so that errors can name the file and the line.
struct manifest_source {
  std::string name;  ///< file name as the user gave it, or "<string>"
  std::string text;  ///< the JSON text
  std::filesystem::path base_dir; ///< relative plugin_path entries are taken from here (output is
                                  ///< relative to the current directory, as on a command line)
};

/// Reads a manifest file. Throws user_error "manifest.unreadable".
[[nodiscard]] manifest_source read_manifest_file(const std::filesystem::path& path);

/// Parses the text. Throws user_error "manifest.syntax" naming file, line and column.
[[nodiscard]] nlohmann::json parse_manifest(const manifest_source& source);

/// Applies one command-line override "/json/pointer=value": the value is parsed as JSON and, when
/// that fails, taken as a string ("null" sets null; it deletes nothing). The pointer ends at the
/// first '='. Missing parents are created as objects; an array element is named by its index, or
/// by the array's size or '-' to append. Throws user_error "manifest.override".
void apply_override(nlohmann::json& doc, std::string_view assignment);

/// One plugin of a resolved experiment, with every parameter present.
struct component {
  std::string plugin;                         ///< its id
  nlohmann::json params;                      ///< complete: defaults filled in
  double weight = 1.0;                        ///< motivation signals only
  std::shared_ptr<const loaded_plugin> library;
  normalization normalize = normalization::none; ///< motivation signals only
  decay_schedule decay;                       ///< motivation signals only
};

struct evaluation_settings {
  bool enabled = true;
  std::int64_t every = 250;   ///< training steps between evaluations
  std::int64_t horizon = 150; ///< steps per evaluation episode
  policy_request::kind policy = policy_request::kind::behavior;
  double epsilon = 0.0;       ///< the evaluation policy's random-action probability
};

/// Which features of the observation a run counts its late steps by (occupancy.csv): for each
/// feature and each of its values, how many of the steps from `from` (a fraction of the run) on end
/// in an observation with that value. Features are integer-valued, with at most
/// max_occupancy_values values between their bounds.
struct occupancy_settings {
  std::vector<std::string> features;
  double from = 0.75;
};
inline constexpr std::int64_t max_occupancy_values = 4096;

/// A task (manifest key `task`): salient events of the world turned into extrinsic reward. At each
/// step the task's reward is the sum of the weights of the step's events it names; it is added to
/// the world's own reward, or replaces it. With end_episode_on_reward a step that earns a task
/// reward (any named event occurs) ends the episode as terminated. Training and evaluation follow
/// it alike.
struct task_settings {
  /// Event name -> weight, in name order; names are in the world's catalogue.
  std::vector<std::pair<std::string, double>> reward_events;
  bool end_episode_on_reward = false;
  bool replace_world_reward = false;
  friend bool operator==(const task_settings&, const task_settings&) = default;
};

/// One phase of a development (manifest key `phases`): `steps` training steps in this phase's
/// world, with its signals, evaluation and task, of the one learner (and layer) that carries over
/// from the phase before with everything it learned.
struct phase_settings {
  std::string name;
  std::int64_t steps = 0;
  component environment;
  std::vector<component> motivation;
  /// Goes on with the previous phase's signal instances (what they learned, their schedules' time)
  /// instead of making them anew from `motivation`, which then holds the previous phase's.
  bool keep_motivation = false;
  evaluation_settings evaluation;
  std::optional<task_settings> task; ///< absent: the world's own reward
};

/// The phase an experiment without `phases` runs as: the experiment itself.
inline constexpr std::string_view single_phase_name = "main";

/// One variant, fully resolved: what one run needs.
struct experiment {
  std::string variant;   ///< "base" for the base manifest, else the variant's name
  component environment;
  /// The layer between the world and the learner (manifest key `representation`); absent: the
  /// learner and the signals read the world's own observations.
  std::optional<component> representation;
  component learner;
  std::vector<component> motivation;
  std::int64_t steps = 0;
  evaluation_settings evaluation;
  std::optional<task_settings> task; ///< absent: the world's own reward
  occupancy_settings occupancy; ///< the manifest's, the same for every variant
  /// With `phases`: each phase, in order, their steps summing to `steps`; environment, motivation,
  /// evaluation and task above are then the unpatched base's. Empty: one phase (phases_of).
  std::vector<phase_settings> phases;
  /// A point of the manifest's sweep only: the variant it is combined with ("base" or a named
  /// variant), and its values, pointer (as the sweep writes it) -> value. Empty otherwise.
  std::string over;
  nlohmann::json point = nlohmann::json::object();
};

struct manifest {
  std::string name;
  std::uint64_t root_seed = 0;
  std::vector<std::uint64_t> seeds;      ///< seed indices; each run (variant, seed) derives its streams from (root_seed, seed)
  std::filesystem::path output;          ///< the run directory (absolute)
  std::vector<std::filesystem::path> plugin_path;
  /// Base first (unless run_base is false), then variants by name. With a sweep, each of those
  /// combined with every point of the sweep instead, in the sweep's canonical order.
  std::vector<experiment> variants;
  std::size_t sweep_points = 0;          ///< points of the sweep; 0 without one
  std::string baseline;                  ///< the variant comparisons measure against; empty: the default
  nlohmann::json resolved;               ///< the whole manifest with every default filled in
};

/// The phases `e` runs: e.phases, or without any, one phase named single_phase_name that is `e`.
[[nodiscard]] std::vector<phase_settings> phases_of(const experiment& e);

/// Validates `doc` and resolves every plugin through `resolver` (after appending the manifest's
/// plugin_path). Throws user_error whose message names the file, the JSON pointer of the bad value,
/// its line when it can be found in source.text, what was expected, and "did you mean" for near
/// misses. Ids: "manifest.unknown_key", "manifest.missing_key", "manifest.type", "manifest.range",
/// "manifest.choice", "manifest.kind", "manifest.capability", "manifest.reads", "manifest.variant",
/// "manifest.conflict" and "manifest.duplicate" (seeds, sweep, phases), "manifest.sweep", "manifest.phase", "manifest.nothing_to_run", and the
/// resolver's own ("registry.unknown_id", ...) prefixed with where the id is written. With a
/// `task`, the environment is created once per distinct (plugin, params) to read its event
/// catalogue; an exception from it is reported as its "plugin.exception" at /environment.
///
/// Numbers: an integer is accepted where a real is expected, and a real with no fractional part
/// (2.0, 1e3) where an integer is; params and the resolved manifest hold them converted to the
/// expected type. The base is validated as a complete experiment even when run_base is false. A
/// variant may change only environment, representation, learner, motivation, steps, evaluation,
/// task and phases; an error in a value its patch sets points into the patch (/variants/<name>/...), an error
/// in a base value that only the variant rejects points at the base value and adds "(in variant
/// '<name>')".
/// Evaluation policy "skill" is refused for a learner without skill_policy_capability only while
/// evaluation is enabled. A `sweep` maps pointers into the experiment keys to lists of values;
/// every point (the product of the lists, or with sweep_mode "zip" the lists paired) is resolved
/// over the base and over each named variant, and an error in a value a point sets points into
/// the sweep (/sweep/<pointer>/<index>) and names the point's variant. `phases` lists phases, each
/// {name, steps, keep_motivation} and merge patches over the experiment for environment,
/// motivation, evaluation and task; each phase is resolved as the experiment so patched, and its
/// world must have the first phase's spec (else "manifest.phase", naming what differs).
[[nodiscard]] manifest resolve_manifest(const nlohmann::json& doc, const manifest_source& source,
                                        plugin_resolver& resolver);

/// Why representation `layer`, which reads the observation parts `reads`, cannot be given what
/// environment `world` yields (`world_yields`): the sentence of the manifest's "manifest.reads"
/// refusal; nullopt when it reads at least one of them (or nothing at all).
[[nodiscard]] std::optional<std::string> representation_reads_problem(std::string_view layer, std::uint32_t reads,
                                                                      std::string_view world,
                                                                      std::uint32_t world_yields);

/// What `other`'s spec has that `first`'s has not, the first difference of states, actions,
/// features, events and sparse features ("728 states, not 608"); "" when the specs are the same.
/// The learner of a development is made for its first phase's world, so every later phase's world
/// must have none ("manifest.phase").
[[nodiscard]] std::string spec_difference(const environment_spec& first, const environment_spec& other);

/// The closest of `candidates` to `word` (the first of equally close ones) when it is at most
/// max(1, size of word / 3) edits away. An edit inserts, deletes or replaces a character or swaps
/// two adjacent ones (optimal string alignment: a swap is the commonest slip, "alpah").
[[nodiscard]] std::optional<std::string> did_you_mean(std::string_view word,
                                                      const std::vector<std::string>& candidates);

/// 1-based line of the value at `pointer` in `text` (valid JSON), or 0 when it is not there. With
/// duplicate keys the last counts, as it does for the parser.
[[nodiscard]] int line_of(std::string_view text, const nlohmann::json::json_pointer& pointer);

} // namespace imrl::runtime
