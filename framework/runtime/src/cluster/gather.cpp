#include <imrl/runtime/cluster.hpp>
#include <imrl/runtime/errors.hpp>

#include <fmt/format.h>

namespace imrl::runtime {

namespace fs = std::filesystem;
using json = nlohmann::json;

manifest recorded_manifest(const fs::path& dir, plugin_resolver& resolver) {
  const json sweep = run_store::recorded_sweep(dir);
  const json& recorded = sweep.at("manifest");
  // The plugin folders as the sweep found them (absolute), since those the manifest names may be
  // relative to a manifest file that is not here.
  json doc = recorded;
  if (sweep.contains("plugin_dirs")) doc["plugin_path"] = sweep["plugin_dirs"];
  doc["output"] = fs::absolute(dir).lexically_normal().string();
  // The resolved manifest writes "no baseline given" as "", which a manifest may not say.
  if (doc.value("baseline", std::string()).empty()) doc.erase("baseline");
  const manifest_source source{(dir / run_store_folder / "sweep.json").string(), doc.dump(2), dir};
  manifest m = resolve_manifest(doc, source, resolver);
  // The manifest exactly as the runs recorded it: the result files say what the sweep ran.
  m.resolved = recorded;
  // Checked here, before any reader of the store divides by it or sizes a table with it.
  check_recorded_shard_count(sweep, dir, m.variants.size() * m.seeds.size());
  return m;
}

gathered_runs gather_runs(const run_store& store, const manifest& m) {
  gathered_runs out;
  const std::size_t per_variant = m.seeds.size();
  for (std::size_t i = 0; i < m.variants.size() * per_variant; ++i) {
    const std::size_t v = i / per_variant;
    const std::uint64_t seed = m.seeds[i % per_variant];
    if (std::optional<run_result> saved = store.load(m, v, seed)) {
      out.results.push_back(std::move(*saved));
      continue;
    }
    run_result& absent = out.results.emplace_back();
    absent.variant_index = v;
    absent.seed = seed;
    absent.missing = true;
    out.missing.push_back({v, seed, i % store.shard_count()});
  }
  return out;
}

sweep_status survey(const run_store& store, const manifest& m) {
  sweep_status status;
  status.shard_count = store.shard_count();
  for (const experiment& e : m.variants)
    status.variants.push_back({e.variant});
  std::vector<bool> incomplete(status.shard_count, false);
  const std::size_t per_variant = m.seeds.size();
  for (std::size_t i = 0; i < m.variants.size() * per_variant; ++i) {
    const std::size_t v = i / per_variant;
    const std::uint64_t seed = m.seeds[i % per_variant];
    sweep_status::variant_tally& tally = status.variants[v];
    try {
      if (const std::optional<run_result> saved = store.load(m, v, seed)) {
        ++(saved->ok ? tally.ok : tally.failed);
        continue;
      }
    } catch (const user_error& e) {
      // Another sweep's record is listed like a damaged one: it is no record of this run either,
      // and deleting it has --resume run the run again.
      if (e.id() != "run.damaged_record" && e.id() != "run.foreign_record") throw;
      ++tally.damaged;
      status.damaged.push_back({v, seed, i % status.shard_count, e});
      incomplete[i % status.shard_count] = true;
      continue;
    }
    ++tally.missing;
    status.missing.push_back({v, seed, i % status.shard_count});
    incomplete[i % status.shard_count] = true;
  }
  for (std::size_t k = 0; k < incomplete.size(); ++k)
    if (incomplete[k]) status.incomplete_shards.push_back(k);
  return status;
}

json to_json(const sweep_status& status, const manifest& m) {
  json variants = json::object();
  std::size_t ok = 0, failed = 0;
  for (const sweep_status::variant_tally& t : status.variants) {
    variants[t.variant] = {{"ok", t.ok}, {"failed", t.failed}, {"damaged", t.damaged}, {"missing", t.missing}};
    ok += t.ok;
    failed += t.failed;
  }
  json missing = json::array();
  for (const missing_run& r : status.missing)
    missing.push_back({{"variant", m.variants[r.variant_index].variant}, {"seed", r.seed}, {"shard", r.shard}});
  json damaged = json::array();
  for (const damaged_run& r : status.damaged)
    damaged.push_back({{"variant", m.variants[r.variant_index].variant},
                       {"seed", r.seed},
                       {"shard", r.shard},
                       {"error", r.error.what()}});
  return {{"runs", m.variants.size() * m.seeds.size()},
          {"ok", ok},
          {"failed", failed},
          {"missing", missing},
          {"damaged", damaged},
          {"shards", status.shard_count},
          {"incomplete_shards", status.incomplete_shards},
          {"variants", variants},
          {"complete", status.complete()}};
}

} // namespace imrl::runtime
