#include <imrl/runtime/results.hpp>
#include <imrl/runtime/sha256.hpp>

#include "csv_text.hpp"
#include "learner_reports.hpp"

#include <fmt/compile.h>
#include <fmt/format.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <future>
#include <limits>
#include <map>
#include <set>

namespace imrl::runtime {
namespace {

constexpr std::size_t acquisition_window = 10;
constexpr std::size_t acquisition_needed = 8;
constexpr std::size_t final_window = 20;

const std::string& event_name(const run_result& r, event_id e) { return r.event_names.at(static_cast<std::size_t>(e)); }

// A CSV file's rows are formatted in pieces of at most this many rows of one run (about a
// megabyte of text), so that a file of any size needs a bounded amount of memory.
constexpr std::size_t csv_piece_rows = std::size_t{1} << 14;

/// `text` in gzip's form (RFC 1952), as one member, at zlib's fastest level. Members one after
/// another are one gzip file, which gzip, zlib, pandas and R read whole: so pieces of a file can be
/// packed on two cores and the file still comes out the same.
std::string gzip_member(std::string_view text) {
  z_stream stream{};
  constexpr int gzip_wrapper = 16; // added to the window bits: a gzip header and trailer, not zlib's
  if (deflateInit2(&stream, Z_BEST_SPEED, Z_DEFLATED, MAX_WBITS + gzip_wrapper, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw std::runtime_error("zlib could not start compressing");
  std::string packed(deflateBound(&stream, static_cast<uLong>(text.size())), '\0');
  // zlib's interface is not const-correct; it does not write to the input.
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
  stream.avail_in = static_cast<uInt>(text.size());
  stream.next_out = reinterpret_cast<Bytef*>(packed.data());
  stream.avail_out = static_cast<uInt>(packed.size());
  const int status = deflate(&stream, Z_FINISH);
  packed.resize(stream.total_out);
  deflateEnd(&stream);
  if (status != Z_STREAM_END) throw std::runtime_error("zlib could not compress a piece of a result file");
  return packed;
}

enum class csv_form { text, gzip };

// Hands `sink` the header, then every run's rows in (variant, seed) order; `row` appends one row's
// fields after "variant,seed,". The formats are compiled (FMT_COMPILE): the rows are most of a
// sweep's output, and formatting their numbers is most of the cost of writing them. So pieces are
// formatted (and, in gzip form, packed) two at a time, the second by a helper thread, and handed
// to the sink in order: the file comes out the same, and two cores share the work.
template <class Rows, class Format>
void long_csv(const content_sink& sink, const manifest& m, const std::vector<run_result>& results,
              std::string_view header, Rows rows_of, Format row, csv_form form = csv_form::text) {
  struct piece {
    const run_result* run;
    std::size_t begin, end;
  };
  std::vector<piece> pieces;
  for (const run_result& r : results) {
    if (!r.ok) continue;
    const std::size_t n = rows_of(r).size();
    for (std::size_t begin = 0; begin < n; begin += csv_piece_rows)
      pieces.push_back({&r, begin, std::min(n, begin + csv_piece_rows)});
  }
  struct piece_text {
    fmt::memory_buffer text;
    std::string packed;
  };
  const auto finish = [form](piece_text& out) {
    if (form == csv_form::gzip) out.packed = gzip_member(std::string_view(out.text.data(), out.text.size()));
  };
  const auto format = [&](const piece& p, piece_text& out) {
    out.text.clear();
    const std::string prefix = fmt::format(FMT_COMPILE("{},{},"), csv_field(m.variants[p.run->variant_index].variant), p.run->seed);
    const auto& rows = rows_of(*p.run);
    for (std::size_t i = p.begin; i < p.end; ++i) {
      out.text.append(prefix);
      row(out.text, *p.run, rows[i]);
      out.text.push_back('\n');
    }
    finish(out);
  };
  const auto hand_over = [&](const piece_text& out) {
    sink(form == csv_form::gzip ? std::string_view(out.packed) : std::string_view(out.text.data(), out.text.size()));
  };

  piece_text first, second;
  first.text.append(header);
  first.text.push_back('\n');
  finish(first);
  hand_over(first);
  for (std::size_t i = 0; i < pieces.size(); i += 2) {
    std::future<void> helper;
    if (i + 1 < pieces.size()) helper = std::async(std::launch::async, [&, i] { format(pieces[i + 1], second); });
    format(pieces[i], first);
    hand_over(first);
    if (helper.valid()) {
      helper.get();
      hand_over(second);
    }
  }
}

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

} // namespace

const std::string& phase_index::ending_at(std::int64_t step) const {
  const auto found = std::lower_bound(ends.begin(), ends.end(), step);
  return names.at(found == ends.end() ? names.size() - 1 : static_cast<std::size_t>(found - ends.begin()));
}

const std::string& phase_index::starting_at(std::int64_t start) const {
  const auto found = std::upper_bound(ends.begin(), ends.end(), start);
  return names.at(found == ends.end() ? names.size() - 1 : static_cast<std::size_t>(found - ends.begin()));
}

phase_index phase_index_of(const experiment& e) {
  phase_index index;
  std::int64_t end = 0;
  for (const phase_settings& p : phases_of(e)) {
    index.names.push_back(p.name);
    index.ends.push_back(end += p.steps);
  }
  return index;
}

std::vector<phase_index> phase_indices(const manifest& m) {
  std::vector<phase_index> out;
  for (const experiment& e : m.variants) out.push_back(phase_index_of(e));
  return out;
}

std::int64_t acquisition_step(const std::vector<bool>& achieved, const std::vector<std::int64_t>& steps) {
  const std::size_t n = achieved.size();
  const std::size_t window = std::min(acquisition_window, n);
  const auto needed = static_cast<std::size_t>(
      std::ceil(static_cast<double>(window * acquisition_needed) / static_cast<double>(acquisition_window)));
  for (std::size_t i = 0; i + window <= n && window > 0; ++i) {
    if (!achieved[i]) continue;
    const auto hits = static_cast<std::size_t>(std::count(achieved.begin() + static_cast<std::ptrdiff_t>(i),
                                                          achieved.begin() + static_cast<std::ptrdiff_t>(i + window), true));
    if (hits >= needed) return steps[i];
  }
  return -1;
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = static_cast<std::size_t>(std::ceil(pos));
  const double frac = pos - static_cast<double>(lo);
  if (lo == hi || frac == 0.0) return values[lo];
  if (std::isinf(values[hi])) return values[hi];
  return values[lo] + frac * (values[hi] - values[lo]);
}

namespace {

/// `per_seed` (each seed's value as summary.json gives it) with the median and quartiles over
/// seeds of `values`, where +inf stands for a seed without one (null when a quantile lands on it).
nlohmann::json over_seeds(nlohmann::json per_seed, const std::vector<double>& values) {
  return {{"per_seed", std::move(per_seed)},
          {"median", finite_or_null(quantile(values, 0.5))},
          {"q1", finite_or_null(quantile(values, 0.25))},
          {"q3", finite_or_null(quantile(values, 0.75))}};
}

/// Per event, over the runs' evaluations after `first_step` steps and at most `last_step`: the
/// acquisition step (counted from first_step) and the final evaluations' achievement.
nlohmann::json event_summary(const std::vector<const run_result*>& runs, std::int64_t first_step,
                             std::int64_t last_step) {
  nlohmann::json events = nlohmann::json::object();
  const std::size_t event_count = runs.empty() ? 0 : runs.front()->event_names.size();
  for (std::size_t e = 0; e < event_count; ++e) {
    nlohmann::json per_seed = nlohmann::json::array();
    std::vector<double> acquisitions;
    std::size_t final_total = 0, final_hits = 0;
    std::vector<double> final_steps;
    for (const run_result* r : runs) {
      std::vector<bool> achieved;
      std::vector<std::int64_t> at;
      std::vector<std::int32_t> steps;
      for (const evaluation_row& row : r->evaluation) {
        if (static_cast<std::size_t>(row.event) != e || row.step <= first_step || row.step > last_step) continue;
        achieved.push_back(row.achieved);
        at.push_back(row.step - first_step);
        steps.push_back(row.steps);
      }
      const std::int64_t acq = acquisition_step(achieved, at);
      per_seed.push_back(acq >= 0 ? nlohmann::json(acq) : nlohmann::json(nullptr));
      acquisitions.push_back(acq >= 0 ? static_cast<double>(acq) : std::numeric_limits<double>::infinity());
      for (std::size_t i = achieved.size() - std::min(final_window, achieved.size()); i < achieved.size(); ++i) {
        ++final_total;
        final_hits += achieved[i] ? 1 : 0;
        final_steps.push_back(steps[i]);
      }
    }
    const auto acquired = static_cast<std::size_t>(
        std::count_if(acquisitions.begin(), acquisitions.end(), [](double a) { return std::isfinite(a); }));
    nlohmann::json acquisition = over_seeds(std::move(per_seed), acquisitions);
    acquisition["acquired"] = acquired;
    events[runs.front()->event_names[e]] = {
        {"acquisition_step", std::move(acquisition)},
        {"final",
         {{"evaluations_per_seed", std::min(final_window, final_total / std::max<std::size_t>(runs.size(), 1))},
          {"achievement_rate", final_total ? finite_or_null(static_cast<double>(final_hits) / static_cast<double>(final_total))
                                           : nlohmann::json(nullptr)},
          {"median_steps", finite_or_null(quantile(final_steps, 0.5))}}}};
  }
  return events;
}

/// What the extrinsic reward of phase `k` came to over the runs: the steps into the phase until
/// the first reward (null for a seed that never earned one), and the reward per 1,000 steps over
/// the phase's last tenth.
nlohmann::json reward_summary(const std::vector<const run_result*>& runs, std::size_t k) {
  nlohmann::json first = nlohmann::json::array(); // integer steps, null for a seed never rewarded
  std::vector<double> firsts, lates;
  std::size_t rewarded = 0;
  for (const run_result* r : runs) {
    const phase_reward& earned = r->phase_rewards.at(k);
    if (earned.first_reward_step >= 0) {
      ++rewarded;
      first.push_back(earned.first_reward_step);
      firsts.push_back(static_cast<double>(earned.first_reward_step));
    } else {
      first.push_back(nullptr);
      firsts.push_back(std::numeric_limits<double>::infinity());
    }
    lates.push_back(earned.late_steps > 0
                        ? 1000.0 * earned.late_reward / static_cast<double>(earned.late_steps)
                        : 0.0);
  }
  nlohmann::json first_reward = over_seeds(std::move(first), firsts);
  first_reward["rewarded"] = rewarded;
  return {{"first_reward_step", std::move(first_reward)}, {"late_reward_per_1000_steps", over_seeds(lates, lates)}};
}

} // namespace

nlohmann::json summarize(const manifest& m, const std::vector<run_result>& results) {
  nlohmann::json variants = nlohmann::json::object();
  nlohmann::json failed = nlohmann::json::array();
  for (std::size_t v = 0; v < m.variants.size(); ++v) {
    std::vector<const run_result*> runs;
    for (const run_result& r : results) {
      if (r.variant_index != v) continue;
      if (r.ok) {
        runs.push_back(&r);
      } else if (!r.missing) {
        failed.push_back({{"variant", m.variants[v].variant}, {"seed", r.seed}, {"reason", r.error}});
      }
    }
    nlohmann::json events = event_summary(runs, 0, m.variants[v].steps);
    nlohmann::json seeds = nlohmann::json::array();
    for (const run_result* r : runs) seeds.push_back(r->seed);
    variants[m.variants[v].variant] = {
        {"runs", runs.size()}, {"seeds", seeds}, {"steps", m.variants[v].steps}, {"events", events}};
    if (!m.variants[v].phases.empty()) {
      // Each phase on its own: its acquisitions counted from the phase's first step.
      nlohmann::json per_phase = nlohmann::json::object();
      std::int64_t first_step = 0;
      for (std::size_t k = 0; k < m.variants[v].phases.size(); ++k) {
        const phase_settings& p = m.variants[v].phases[k];
        per_phase[p.name] = {{"first_step", first_step},
                             {"steps", p.steps},
                             {"events", event_summary(runs, first_step, first_step + p.steps)},
                             {"extrinsic", reward_summary(runs, k)}};
        first_step += p.steps;
      }
      variants[m.variants[v].variant]["phases"] = std::move(per_phase);
    }
    if (!m.variants[v].over.empty()) {
      variants[m.variants[v].variant]["over"] = m.variants[v].over;
      variants[m.variants[v].variant]["point"] = m.variants[v].point;
    }
  }
  return {{"name", m.name},
          {"steps", m.variants.empty() ? 0 : m.variants.front().steps},
          {"acquisition", {{"window", acquisition_window}, {"needed", acquisition_needed}}},
          {"variants", variants},
          {"failed_runs", failed}};
}

std::string utc_timestamp() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

namespace {

/// intrinsic_bins.json: what Figure 2 draws, read in milliseconds where intrinsic.csv.gz would take
/// seconds: per variant, each seed's occurrences and reward sums per event in bins of
/// intrinsic_bin_steps steps, and every occurrence of its first run (the one the figure shows).
nlohmann::json intrinsic_bins(const manifest& m, const std::vector<run_result>& results) {
  nlohmann::json events = nlohmann::json::array(); // in the order they first appear in intrinsic.csv.gz
  std::set<std::string> seen;
  nlohmann::json variants = nlohmann::json::array();
  std::vector<std::ptrdiff_t> entry_of(m.variants.size(), -1);
  for (const run_result& r : results) {
    if (!r.ok) continue;
    if (entry_of[r.variant_index] < 0) {
      entry_of[r.variant_index] = static_cast<std::ptrdiff_t>(variants.size());
      variants.push_back({{"name", m.variants[r.variant_index].variant},
                          {"steps", m.variants[r.variant_index].steps},
                          {"seeds", nlohmann::json::array()},
                          {"last_step", nullptr},
                          {"first_run", nullptr},
                          {"events", nlohmann::json::object()}});
    }
    nlohmann::json& variant = variants[static_cast<std::size_t>(entry_of[r.variant_index])];
    // The run Figure 2 shows: the variant's first with rows in intrinsic.csv.gz or evaluation.csv.
    const bool first = variant["first_run"].is_null() && (!r.intrinsic.empty() || !r.evaluation.empty());
    if (first) variant["first_run"] = {{"seed", r.seed}, {"events", nlohmann::json::object()}};
    if (r.intrinsic.empty()) continue;
    variant["seeds"].push_back(r.seed);
    const std::int64_t steps = std::max<std::int64_t>(m.variants[r.variant_index].steps, 1);
    const auto bins = static_cast<std::size_t>((steps + intrinsic_bin_steps - 1) / intrinsic_bin_steps);
    std::map<event_id, std::pair<std::vector<std::int64_t>, std::vector<double>>> binned;
    std::int64_t last_step = variant["last_step"].is_null() ? 0 : variant["last_step"].get<std::int64_t>();
    for (const intrinsic_row& x : r.intrinsic) {
      const std::string& event = event_name(r, x.event);
      if (seen.insert(event).second) events.push_back(event);
      auto& [occurrences, reward_sum] = binned[x.event];
      if (occurrences.empty()) {
        occurrences.assign(bins, 0);
        reward_sum.assign(bins, 0.0);
      }
      // Bin b holds steps b * width + 1 .. (b + 1) * width: a step is the transition that ends there.
      const auto bin = static_cast<std::size_t>(std::clamp<std::int64_t>((x.step - 1) / intrinsic_bin_steps, 0,
                                                                          static_cast<std::int64_t>(bins) - 1));
      ++occurrences[bin];
      reward_sum[bin] += x.reward;
      last_step = std::max(last_step, x.step);
      if (first) {
        nlohmann::json& shown = variant["first_run"]["events"][event];
        if (shown.is_null()) shown = {{"step", nlohmann::json::array()}, {"reward", nlohmann::json::array()}};
        shown["step"].push_back(x.step);
        shown["reward"].push_back(x.reward);
      }
    }
    variant["last_step"] = last_step;
    for (const auto& [id, sums] : binned) {
      nlohmann::json& event = variant["events"][event_name(r, id)];
      if (event.is_null()) event = {{"seeds", nlohmann::json::array()}, {"occurrences", nlohmann::json::array()}, {"reward_sum", nlohmann::json::array()}};
      event["seeds"].push_back(r.seed);
      event["occurrences"].push_back(sums.first);
      event["reward_sum"].push_back(sums.second);
    }
  }
  return {{"bin_steps", intrinsic_bin_steps}, {"events", events}, {"variants", variants}};
}

} // namespace

void write_run_directory(const std::filesystem::path& dir, const manifest& m, const std::vector<run_result>& results,
                         const provenance_info& info, const std::function<void()>& figure_inputs_written) {
  std::filesystem::create_directories(dir);
  write_file_atomically(dir / "manifest.resolved.json", m.resolved.dump(2) + "\n");

  const std::vector<phase_index> phases = phase_indices(m);
  const auto phase_ending_at = [&phases](const run_result& r, std::int64_t step) -> const std::string& {
    return phases[r.variant_index].ending_at(step);
  };
  write_file_atomically(dir / "evaluation.csv", [&](const content_sink& sink) {
    long_csv(sink, m, results, "variant,seed,step,event,steps,achieved,phase",
             [](const run_result& r) -> const auto& { return r.evaluation; },
             [&phase_ending_at](fmt::memory_buffer& out, const run_result& r, const evaluation_row& x) {
               fmt::format_to(std::back_inserter(out), FMT_COMPILE("{},{},{},{},{}"), x.step, event_name(r, x.event),
                              x.steps, x.achieved ? 1 : 0, phase_ending_at(r, x.step));
             });
  });
  write_file_atomically(dir / "intrinsic_bins.json", intrinsic_bins(m, results).dump() + "\n");
  const std::vector<std::string> learner_reports = write_learner_reports(dir, m, results);
  // The rest is not the figures': they may be drawn meanwhile.
  if (figure_inputs_written) figure_inputs_written();
  write_file_atomically(dir / "episodes.csv", [&](const content_sink& sink) {
    long_csv(sink, m, results, "variant,seed,episode,start_step,steps,return_ext,return_int,phase",
             [](const run_result& r) -> const auto& { return r.episodes; },
             [&phases](fmt::memory_buffer& out, const run_result& r, const episode_row& e) {
               fmt::format_to(std::back_inserter(out), FMT_COMPILE("{},{},{},{},{},{}"), e.episode, e.start_step,
                              e.steps, e.return_ext, e.return_int, phases[r.variant_index].starting_at(e.start_step));
             });
  });
  // One raw_<i> column per signal position (the i-th entry of a phase's motivation list); a
  // variant or phase with fewer signals leaves the rest empty, so every run fits one tidy table.
  std::size_t raw_columns = 0;
  for (const experiment& e : m.variants)
    for (const phase_settings& p : phases_of(e)) raw_columns = std::max(raw_columns, p.motivation.size());
  std::string intrinsic_header = "variant,seed,step,event,reward";
  for (std::size_t i = 0; i < raw_columns; ++i) fmt::format_to(std::back_inserter(intrinsic_header), ",raw_{}", i);
  intrinsic_header += ",phase";
  write_file_atomically(dir / "intrinsic.csv.gz", [&](const content_sink& sink) {
    long_csv(sink, m, results, intrinsic_header, [](const run_result& r) -> const auto& { return r.intrinsic; },
             [raw_columns, &phase_ending_at](fmt::memory_buffer& out, const run_result& r, const intrinsic_row& x) {
               fmt::format_to(std::back_inserter(out), FMT_COMPILE("{},{},{}"), x.step, event_name(r, x.event),
                              x.reward);
               const auto row = static_cast<std::size_t>(&x - r.intrinsic.data());
               for (std::size_t i = 0; i < raw_columns; ++i) {
                 const double raw = i < r.signal_count ? r.intrinsic_raw[row * r.signal_count + i]
                                                       : std::numeric_limits<double>::quiet_NaN();
                 if (std::isnan(raw)) {
                   out.push_back(',');
                 } else {
                   fmt::format_to(std::back_inserter(out), FMT_COMPILE(",{}"), raw);
                 }
               }
               out.push_back(',');
               out.append(phase_ending_at(r, x.step));
             },
             csv_form::gzip);
  });
  const std::vector<std::string> recorded = m.variants.empty() ? std::vector<std::string>{}
                                                                 : m.variants.front().occupancy.features;
  if (!recorded.empty()) {
    write_file_atomically(dir / "occupancy.csv", [&](const content_sink& sink) {
      long_csv(sink, m, results, "variant,seed,feature,value,steps,phase",
               [](const run_result& r) -> const auto& { return r.occupancy; },
               [&recorded, &phases](fmt::memory_buffer& out, const run_result& r, const occupancy_row& x) {
                 fmt::format_to(std::back_inserter(out), FMT_COMPILE("{},{},{},{}"), recorded.at(x.feature), x.value,
                                x.steps, phases[r.variant_index].names.at(x.phase));
               });
    });
  }

  std::string runs = "variant,seed,status,reason,seconds\n";
  for (const run_result& r : results) {
    fmt::format_to(std::back_inserter(runs), "{},{},{},{},{:.3f}\n", csv_field(m.variants[r.variant_index].variant),
                   r.seed,
                   r.ok        ? "ok"
                   : r.missing ? "missing"
                               : "failed",
                   csv_field(r.error), r.seconds);
  }
  write_file_atomically(dir / "runs.csv", runs);
  write_file_atomically(dir / "summary.json", summarize(m, results).dump(2) + "\n");

  nlohmann::json plugins = nlohmann::json::array();
  std::set<std::string> seen;
  auto add_plugin = [&](const component& c) {
    if (!seen.insert(c.plugin).second) return;
    const auto& d = c.library->descriptor();
    const std::filesystem::path& path = c.library->path();
    plugins.push_back({{"id", c.plugin},
                       {"version", d.version},
                       {"path", path.string()},
                       {"sha256", path.empty() ? "" : sha256_file_hex(path)}});
  };
  for (const experiment& e : m.variants) {
    add_plugin(e.environment);
    if (e.representation) add_plugin(*e.representation);
    add_plugin(e.learner);
    for (const component& c : e.motivation) add_plugin(c);
  }
  nlohmann::json provenance = {{"host_version", info.host_version},
                               {"git_commit", info.git_commit},
                               {"compiler", info.compiler},
                               {"command", info.command_line},
                               {"started_at", info.started_at},
                               {"resumed_at", info.resumed_at},
                               {"shards", info.shards},
                               {"finished_at", utc_timestamp()},
                               {"root_seed", m.root_seed},
                               {"seeds", m.seeds},
                               {"plugins", plugins},
                               {"learner_reports", learner_reports}};
  if (info.shards.empty()) provenance.erase("shards");
  write_file_atomically(dir / "provenance.json", provenance.dump(2) + "\n");
}

} // namespace imrl::runtime
