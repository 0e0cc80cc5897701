#include <imrl/runtime/results.hpp>
#include <imrl/runtime/run_store.hpp>
#include <imrl/runtime/sha256.hpp>

#include "learner_reports.hpp"
#include "run_record.hpp"

#include <fmt/format.h>
#include <zlib.h>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cstring>
#include <map>
#include <stdexcept>

namespace imrl::runtime {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// Bumped whenever the record layout changes: a store written by another version is refused, not
// misread. 6: the run's fingerprint after its seed.
constexpr std::uint32_t record_format = 6;
constexpr std::string_view record_magic = "imrl-run";
// 2: the sweep's fingerprint.
constexpr std::uint32_t sweep_format = 2;
// Of a fingerprint, the hex digits that messages show: enough to tell two apart.
constexpr std::size_t shown_fingerprint = 16;
// A saved record is packed: this magic, the record's size (8 bytes) and the record compressed
// with zlib. A record is mostly doubles and counters that repeat: packed, it takes a fraction of
// the disk, for a few milliseconds of a run that took hundreds.
constexpr std::string_view packed_magic = "imrl-rz1";
// zlib's fastest level: most of the saving of the default level at a fraction of its time.
constexpr int packing_level = Z_BEST_SPEED;

/// FNV-1a, 64 bits: enough to tell a damaged record from a whole one.
std::uint64_t checksum(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

/// Writes a record of a size known in advance at the start of `buffer`, which grows to hold it and
/// is never shrunk: a record is most of a run's memory, and growing it by appending copied it
/// again at every doubling, while a buffer used again for the next record costs neither an
/// allocation nor the page faults of fresh memory.
class record_writer {
public:
  /// `body_size`: the bytes of every field to come, the checksum not included.
  record_writer(std::string& buffer, std::size_t body_size) : out_(buffer), size_(body_size + sizeof(std::uint64_t)) {
    if (out_.size() < size_) out_.resize(size_);
    at_ = out_.data();
  }
  void u64(std::uint64_t v) { raw(&v, sizeof v); }
  void i64(std::int64_t v) { raw(&v, sizeof v); }
  void i32(std::int32_t v) { raw(&v, sizeof v); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void flag(bool v) {
    const char byte = v ? '\1' : '\0';
    raw(&byte, 1);
  }
  void text(std::string_view s) {
    u64(s.size());
    raw(s.data(), s.size());
  }
  /// The record, once exactly `body_size` bytes were written (std::logic_error otherwise); valid
  /// until the buffer changes.
  std::string_view finish() {
    const auto body = static_cast<std::size_t>(at_ - out_.data());
    if (body + sizeof(std::uint64_t) != size_) throw std::logic_error("a run record's size was miscounted");
    u64(checksum(std::string_view(out_.data(), body)));
    return {out_.data(), size_};
  }
  /// The bytes text(s) writes.
  static constexpr std::size_t text_size(std::string_view s) noexcept { return sizeof(std::uint64_t) + s.size(); }

private:
  void raw(const void* p, std::size_t n) {
    if (n > size_ - static_cast<std::size_t>(at_ - out_.data()))
      throw std::logic_error("a run record's size was miscounted");
    std::memcpy(at_, p, n);
    at_ += n;
  }
  std::string& out_;
  std::size_t size_;
  char* at_ = nullptr;
};

class record_reader {
public:
  explicit record_reader(std::string_view bytes) : bytes_(bytes) {}

  std::uint64_t u64() { return fixed<std::uint64_t>(); }
  std::int64_t i64() { return fixed<std::int64_t>(); }
  std::int32_t i32() { return fixed<std::int32_t>(); }
  double f64() { return std::bit_cast<double>(u64()); }
  bool flag() {
    const auto v = fixed<unsigned char>();
    if (v > 1) throw std::runtime_error("a flag that is neither 0 nor 1");
    return v == 1;
  }
  std::string text() {
    const std::uint64_t n = count(1);
    std::string s(bytes_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  /// A count of items of `item_size` bytes each, refused when they cannot all be in what is left,
  /// so a damaged count never asks for a huge allocation.
  std::uint64_t count(std::uint64_t item_size) {
    const std::uint64_t n = u64();
    if (n > (bytes_.size() - pos_) / item_size) throw std::runtime_error("it ends early");
    return n;
  }
  [[nodiscard]] bool at_end() const noexcept { return pos_ == bytes_.size(); }

private:
  template <class T> T fixed() {
    if (bytes_.size() - pos_ < sizeof(T)) throw std::runtime_error("it ends early");
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }

  std::string_view bytes_;
  std::size_t pos_ = 0;
};

// Fixed sizes of the rows as encoded, for record_reader::count.
constexpr std::uint64_t intrinsic_row_bytes = 8 + 4 + 8;
constexpr std::uint64_t evaluation_row_bytes = 8 + 4 + 4 + 1;
constexpr std::uint64_t episode_row_bytes = 5 * 8;
constexpr std::uint64_t occupancy_row_bytes = 4 + 2 * 8 + 4;
constexpr std::uint64_t phase_reward_bytes = 3 * 8;

/// Why a file of the store is no file that imrl wrote there, or "" when it is a regular file: the
/// store holds only regular files, and anything else put in their place (a FIFO, which blocks a
/// reader forever; a link to /dev/zero, which never ends; a folder) must be refused, not read.
std::string not_a_regular_file(const struct stat& info) {
  if (S_ISREG(info.st_mode)) return "";
  if (S_ISDIR(info.st_mode)) return "it is a folder, not a file";
  if (S_ISFIFO(info.st_mode)) return "it is a FIFO, not a file";
  if (S_ISSOCK(info.st_mode)) return "it is a socket, not a file";
  if (S_ISCHR(info.st_mode) || S_ISBLK(info.st_mode)) return "it is a device, not a file";
  return "it is not a regular file";
}

/// A descriptor closed on every path out of a scope.
struct open_file {
  explicit open_file(int opened) noexcept : fd(opened) {}
  open_file(const open_file&) = delete;
  open_file& operator=(const open_file&) = delete;
  ~open_file() {
    if (fd >= 0) ::close(fd);
  }
  const int fd;
};

/// The bytes of the store's `file`. It is opened without following a symbolic link and without
/// waiting for a FIFO's writer, then read only when the opened descriptor is a regular file:
/// std::runtime_error saying what it is instead; user_error "io.read" when it cannot be read.
std::string read_store_file(const fs::path& file) {
  const open_file opened{::open(file.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC)};
  const int fd = opened.fd;
  if (fd < 0) {
    if (errno == ELOOP) throw std::runtime_error("it is a symbolic link, not a file");
    throw user_error("io.read", fmt::format("cannot read {}: {}", file.string(), std::strerror(errno)));
  }
  struct stat info {};
  if (::fstat(fd, &info) != 0)
    throw user_error("io.read", fmt::format("cannot read {}: {}", file.string(), std::strerror(errno)));
  if (const std::string reason = not_a_regular_file(info); !reason.empty()) throw std::runtime_error(reason);
  std::string bytes(static_cast<std::size_t>(info.st_size), '\0');
  std::size_t done = 0;
  for (;;) {
    if (done == bytes.size()) bytes.resize(done + 4096); // a file that grew since fstat
    const ssize_t n = ::read(fd, bytes.data() + done, bytes.size() - done);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      throw user_error("io.read", fmt::format("cannot read {}: {}", file.string(), std::strerror(errno)));
    }
    done += static_cast<std::size_t>(n);
  }
  bytes.resize(done);
  return bytes;
}

/// read_store_file(), with a file that is not regular reported as user_error "io.read" naming it:
/// for sweep.json and the shards' own records, which are not run records.
std::string read_whole_file(const fs::path& file) {
  try {
    return read_store_file(file);
  } catch (const user_error&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw user_error("io.read", fmt::format("cannot read {}: {}", file.string(), e.what()));
  }
}

fs::path store_dir(const fs::path& dir) { return dir / run_store_folder; }
fs::path sweep_file(const fs::path& dir) { return store_dir(dir) / "sweep.json"; }
fs::path shards_dir(const fs::path& dir) { return store_dir(dir) / "shards"; }

/// Every plugin of `m` by id: its version and the SHA-256 of its file ("" when linked in).
json plugin_identities(const manifest& m) {
  json plugins = json::object();
  auto add = [&](const component& c) {
    if (plugins.contains(c.plugin)) return;
    const fs::path& path = c.library->path();
    plugins[c.plugin] = {{"version", c.library->descriptor().version},
                         {"sha256", path.empty() ? std::string() : sha256_file_hex(path)}};
  };
  for (const experiment& e : m.variants) {
    add(e.environment);
    if (e.representation) add(*e.representation);
    add(e.learner);
    for (const component& c : e.motivation) add(c);
  }
  return plugins;
}

json without_output(json resolved) {
  resolved.erase("output");
  return resolved;
}

std::string brief(const json& value) {
  constexpr std::size_t longest = 60;
  std::string text = value.dump();
  if (text.size() > longest) text = text.substr(0, longest - 3) + "...";
  return text;
}

/// `object[key]` when `object` is an object holding a value of the same type as `fallback`, else
/// `fallback`: a damaged sweep.json must give a message, not a type error.
json member_or(const json& object, const char* key, json fallback) {
  if (!object.is_object() || !object.contains(key) || object[key].type() != fallback.type()) return fallback;
  return object[key];
}

/// Each value that differs between the store's sweep and `m`, as "<pointer>: <stored> in the run
/// directory, <current> in this manifest".
std::vector<std::string> differences(const json& stored, const manifest& m, const json& current_plugins) {
  std::vector<std::string> found;
  const json before = without_output(member_or(stored, "manifest", json::object()));
  const json after = without_output(m.resolved);
  std::map<std::string, std::size_t> appended; // per array: elements the diff has appended ("/-") so far
  for (const json& op : json::diff(before, after)) {
    std::string path = op.at("path").get<std::string>();
    if (path.ends_with("/-")) {
      // An element appended to an array: name it by its index.
      const std::string array = path.substr(0, path.size() - 2);
      const json::json_pointer parent(array);
      const std::size_t index = (before.contains(parent) ? before.at(parent).size() : 0) + appended[array]++;
      path = fmt::format("{}/{}", array, index);
    }
    const json::json_pointer pointer(path);
    const std::string there = op.at("op") != "add" && before.contains(pointer) ? brief(before.at(pointer)) : "absent";
    const std::string here = op.contains("value") ? brief(op.at("value")) : "absent";
    found.push_back(fmt::format("{}: {} in the run directory, {} in this manifest", path, there, here));
  }
  const json stored_plugins = member_or(stored, "plugins", json::object());
  for (const auto& [id, now] : current_plugins.items()) {
    const json then = member_or(stored_plugins, id.c_str(), json::object());
    for (const char* field : {"version", "sha256"}) {
      const json a = member_or(then, field, json(std::string())), b = now.at(field);
      if (a != b)
        found.push_back(fmt::format("plugin {} {}: {} in the run directory, {} in this manifest", id, field,
                                    then.contains(field) ? brief(a) : "absent", brief(b)));
    }
  }
  return found;
}

/// differences(), the first few of them, in one line; "" when there are none.
std::string listed_differences(const json& stored, const manifest& m, const json& current_plugins) {
  const std::vector<std::string> found = differences(stored, m, current_plugins);
  constexpr std::size_t listed = 8;
  std::string list;
  for (std::size_t i = 0; i < std::min(listed, found.size()); ++i)
    list += (i ? "; " : "") + found[i];
  if (found.size() > listed) list += fmt::format("; and {} more", found.size() - listed);
  return list;
}

/// The fingerprint of a sweep (sweep.json's "fingerprint"): of its resolved manifest, its output
/// folder aside (a run directory may be moved), and its plugins. Written with sweep.json and
/// checked whenever it is read, so that a sweep.json changed by hand or by another program is
/// refused, not taken for the sweep that saved the runs.
std::string sweep_fingerprint(const json& resolved, const json& plugins) {
  return sha256_hex(json{{"manifest", without_output(resolved)}, {"plugins", plugins}}.dump());
}

/// What every run of `m` shares of its fingerprint (run_store::fingerprint): the resolved manifest
/// without its output folder and its seed list (a run is the same run in a sweep of more seeds),
/// the root seed, and the plugins' versions and file hashes.
std::string shared_run_fingerprint(const manifest& m, const json& plugins) {
  json resolved = without_output(m.resolved);
  resolved.erase("seeds");
  return sha256_hex(json{{"manifest", resolved}, {"root_seed", m.root_seed}, {"plugins", plugins}}.dump());
}

json read_sweep(const fs::path& dir) {
  const fs::path file = sweep_file(dir);
  const json sweep = json::parse(read_whole_file(file), nullptr, false);
  if (!sweep.is_object() || sweep.value("format", json()) != sweep_format || !sweep.contains("manifest") ||
      !sweep["manifest"].is_object())
    throw user_error("run.not_resumable",
                     fmt::format("cannot resume {}: its sweep state {} is damaged or from another version of imrl; "
                                 "start the sweep over with --force",
                                 dir.string(), file.string()));
  const std::string recorded = member_or(sweep, "fingerprint", json(std::string())).get<std::string>();
  const std::string held = sweep_fingerprint(sweep["manifest"], member_or(sweep, "plugins", json::object()));
  if (recorded != held)
    throw user_error("run.edited_sweep",
                     fmt::format("{} was changed after imrl wrote it: its manifest and plugins have fingerprint {}, "
                                 "and it records {}, so it no longer describes the sweep that saved the runs; "
                                 "restore the file, or start the sweep over with --force",
                                 file.string(), held.substr(0, shown_fingerprint),
                                 recorded.empty() ? "none" : recorded.substr(0, shown_fingerprint)));
  return sweep;
}

void write_sweep(const fs::path& dir, const json& sweep) {
  write_file_atomically(sweep_file(dir), sweep.dump(2) + "\n");
}

json new_sweep(const manifest& m, const json& plugins, const std::string& command, const std::string& started_at) {
  json plugin_dirs = json::array();
  for (const fs::path& p : m.plugin_path)
    plugin_dirs.push_back(p.string());
  return {{"format", sweep_format},
          {"manifest", m.resolved},
          {"fingerprint", sweep_fingerprint(m.resolved, plugins)},
          {"plugin_dirs", plugin_dirs},
          {"plugins", plugins},
          {"command", command},
          {"started_at", started_at},
          {"resumed_at", json::array()}};
}

/// Each shard's record in `dir`, by shard index; every record is written whole, so one that does
/// not parse is not a shard's.
json read_shards(const fs::path& dir) {
  std::map<std::size_t, json> found;
  std::error_code ec;
  for (fs::directory_iterator it(shards_dir(dir), ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().extension() != ".json") continue;
    json record = json::parse(read_whole_file(it->path()), nullptr, false);
    if (record.is_object() && record.contains("shard") && record["shard"].is_number_unsigned()) {
      const auto index = record["shard"].get<std::size_t>();
      found[index] = std::move(record);
    }
  }
  json shards = json::array();
  for (auto& [index, record] : found)
    shards.push_back(std::move(record));
  return shards;
}

/// Runs a filesystem step, reporting its failure as user_error "io.write".
template <class F> void preparing(const fs::path& dir, F&& step) {
  try {
    step();
  } catch (const fs::filesystem_error& e) {
    throw user_error("io.write", fmt::format("cannot prepare the run directory {}: {}", dir.string(), e.what()));
  }
}

/// Creates `inside` (relative to the store) and the folders leading to it, refusing one that is a
/// symbolic link: create_directories would go through it, and the records would be written
/// wherever it leads, outside the run directory.
void make_store_folder(const fs::path& dir, const fs::path& inside) {
  fs::path folder = store_dir(dir);
  const auto make = [&] {
    std::error_code ec;
    if (fs::is_symlink(fs::symlink_status(folder, ec)))
      throw user_error("run.linked_store",
                       fmt::format("{} is a symbolic link: imrl writes the runs of {} only into folders of its "
                                   "own, never through a link; remove the link (--force starts the sweep over)",
                                   folder.string(), dir.string()));
    preparing(dir, [&] { fs::create_directory(folder); });
  };
  make();
  for (const fs::path& part : inside) {
    folder /= part;
    make();
  }
}

void make_record_folders(const fs::path& dir, const manifest& m) {
  for (const experiment& e : m.variants) make_store_folder(dir, fs::path("runs") / e.variant);
}

/// The record of `r` at the start of `buffer`; see record_writer.
std::string_view encode_run_into(std::string& buffer, const run_result& r, std::string_view variant,
                                 std::string_view fingerprint) {
  constexpr std::size_t word = sizeof(std::uint64_t);
  std::size_t size = record_writer::text_size(record_magic) + word + record_writer::text_size(variant) + word +
                     record_writer::text_size(fingerprint) + 1 +
                     record_writer::text_size(r.error) + 2 * word + word;
  for (const std::string& name : r.event_names) size += record_writer::text_size(name);
  size += word;
  for (const learner_report& x : r.reports) {
    size += 2 * word;
    for (const report_table& t : x.tables) {
      size += record_writer::text_size(t.name) + 2 * word;
      for (const std::string& column : t.columns) size += record_writer::text_size(column);
      for (const std::string& row : t.rows) size += record_writer::text_size(row);
    }
  }
  size += word + r.intrinsic.size() * intrinsic_row_bytes + word + word + r.intrinsic_raw.size() * sizeof(double) +
          word + r.evaluation.size() * evaluation_row_bytes + word + r.episodes.size() * episode_row_bytes + word +
          r.occupancy.size() * occupancy_row_bytes + word + r.phase_rewards.size() * phase_reward_bytes;
  record_writer w(buffer, size);
  w.text(record_magic);
  w.u64(record_format);
  w.text(variant);
  w.u64(r.seed);
  w.text(fingerprint);
  w.flag(r.ok);
  w.text(r.error);
  w.f64(r.seconds);
  w.i64(r.steps_done);
  w.u64(r.event_names.size());
  for (const std::string& name : r.event_names) w.text(name);
  w.u64(r.intrinsic.size());
  for (const intrinsic_row& x : r.intrinsic) {
    w.i64(x.step);
    w.i32(x.event);
    w.f64(x.reward);
  }
  w.u64(r.signal_count);
  w.u64(r.intrinsic_raw.size());
  for (const double x : r.intrinsic_raw) w.f64(x);
  w.u64(r.evaluation.size());
  for (const evaluation_row& x : r.evaluation) {
    w.i64(x.step);
    w.i32(x.event);
    w.i32(x.steps);
    w.flag(x.achieved);
  }
  w.u64(r.episodes.size());
  for (const episode_row& x : r.episodes) {
    w.i64(x.episode);
    w.i64(x.start_step);
    w.i64(x.steps);
    w.f64(x.return_ext);
    w.f64(x.return_int);
  }
  w.u64(r.occupancy.size());
  for (const occupancy_row& x : r.occupancy) {
    w.i32(static_cast<std::int32_t>(x.feature));
    w.i64(x.value);
    w.i64(x.steps);
    w.i32(static_cast<std::int32_t>(x.phase));
  }
  w.u64(r.phase_rewards.size());
  for (const phase_reward& x : r.phase_rewards) {
    w.i64(x.first_reward_step);
    w.f64(x.late_reward);
    w.i64(x.late_steps);
  }
  w.u64(r.reports.size());
  for (const learner_report& x : r.reports) {
    w.i64(x.step);
    w.u64(x.tables.size());
    for (const report_table& t : x.tables) {
      w.text(t.name);
      w.u64(t.columns.size());
      for (const std::string& column : t.columns) w.text(column);
      w.u64(t.rows.size());
      for (const std::string& row : t.rows) w.text(row);
    }
  }
  return w.finish();
}

} // namespace

std::string encode_run(const run_result& r, std::string_view variant, std::string_view fingerprint) {
  std::string buffer;
  encode_run_into(buffer, r, variant, fingerprint);
  return buffer;
}

record_of_another_run::record_of_another_run(std::string expected_fingerprint, std::string found_fingerprint)
    : std::runtime_error(fmt::format("it is the record of a run with fingerprint {}, not {}",
                                     found_fingerprint.substr(0, shown_fingerprint),
                                     expected_fingerprint.substr(0, shown_fingerprint))),
      expected(std::move(expected_fingerprint)), found(std::move(found_fingerprint)) {}

namespace {

/// `record` packed (see pack_record) at the start of `buffer`, which grows to hold it and is never
/// shrunk, as in record_writer.
std::string_view pack_record_into(std::string& buffer, std::string_view record) {
  const uLong bound = compressBound(static_cast<uLong>(record.size()));
  const std::size_t header = packed_magic.size() + sizeof(std::uint64_t);
  if (buffer.size() < header + bound) buffer.resize(header + bound);
  std::memcpy(buffer.data(), packed_magic.data(), packed_magic.size());
  const std::uint64_t size = record.size();
  std::memcpy(buffer.data() + packed_magic.size(), &size, sizeof size);
  uLongf packed = bound;
  if (compress2(reinterpret_cast<Bytef*>(buffer.data() + header), &packed,
                reinterpret_cast<const Bytef*>(record.data()), static_cast<uLong>(record.size()),
                packing_level) != Z_OK)
    throw std::runtime_error("zlib could not compress a run record");
  return {buffer.data(), header + packed};
}

} // namespace

std::string pack_record(std::string_view record) {
  std::string buffer;
  const std::size_t size = pack_record_into(buffer, record).size();
  buffer.resize(size);
  return buffer;
}

run_result decode_run(std::string_view bytes, std::string_view variant, std::uint64_t seed,
                      std::string_view fingerprint) {
  if (bytes.starts_with(packed_magic)) {
    const std::size_t header = packed_magic.size() + sizeof(std::uint64_t);
    if (bytes.size() < header) throw std::runtime_error("it ends early");
    std::uint64_t size = 0;
    std::memcpy(&size, bytes.data() + packed_magic.size(), sizeof size);
    // zlib expands at most about 1032 times; a larger claim is damage, and is never allocated.
    constexpr std::uint64_t max_expansion = 1032;
    if (size / max_expansion > bytes.size()) throw std::runtime_error("its packed size is damaged");
    std::string record(size, '\0');
    uLongf unpacked = static_cast<uLongf>(size);
    if (uncompress(reinterpret_cast<Bytef*>(record.data()), &unpacked,
                   reinterpret_cast<const Bytef*>(bytes.data() + header),
                   static_cast<uLong>(bytes.size() - header)) != Z_OK ||
        unpacked != size)
      throw std::runtime_error("its packed contents are damaged");
    return decode_run(record, variant, seed, fingerprint);
  }
  if (bytes.size() < sizeof(std::uint64_t)) throw std::runtime_error("it is too short to be a record");
  const std::string_view body = bytes.substr(0, bytes.size() - sizeof(std::uint64_t));
  std::uint64_t sum = 0;
  std::memcpy(&sum, bytes.data() + body.size(), sizeof sum);
  if (sum != checksum(body)) throw std::runtime_error("its checksum does not match its contents");

  record_reader in(body);
  if (in.text() != record_magic) throw std::runtime_error("it is not a run record");
  if (const std::uint64_t format = in.u64(); format != record_format)
    throw std::runtime_error(fmt::format("it has record format {}, and this imrl reads format {}", format,
                                         record_format));
  run_result r;
  const std::string recorded_variant = in.text();
  r.seed = in.u64();
  if (recorded_variant != variant || r.seed != seed)
    throw std::runtime_error(
        fmt::format("it records variant {} seed {}, not variant {} seed {}", recorded_variant, r.seed, variant, seed));
  if (std::string recorded_fingerprint = in.text(); recorded_fingerprint != fingerprint)
    throw record_of_another_run(std::string(fingerprint), std::move(recorded_fingerprint));
  r.ok = in.flag();
  r.error = in.text();
  r.seconds = in.f64();
  r.steps_done = in.i64();
  r.event_names.resize(in.count(sizeof(std::uint64_t)));
  for (std::string& name : r.event_names) name = in.text();
  r.intrinsic.resize(in.count(intrinsic_row_bytes));
  for (intrinsic_row& x : r.intrinsic) {
    x.step = in.i64();
    x.event = in.i32();
    x.reward = in.f64();
  }
  r.signal_count = in.u64();
  r.intrinsic_raw.resize(in.count(sizeof(double)));
  for (double& x : r.intrinsic_raw) x = in.f64();
  r.evaluation.resize(in.count(evaluation_row_bytes));
  for (evaluation_row& x : r.evaluation) {
    x.step = in.i64();
    x.event = in.i32();
    x.steps = in.i32();
    x.achieved = in.flag();
  }
  r.episodes.resize(in.count(episode_row_bytes));
  for (episode_row& x : r.episodes) {
    x.episode = in.i64();
    x.start_step = in.i64();
    x.steps = in.i64();
    x.return_ext = in.f64();
    x.return_int = in.f64();
  }
  r.occupancy.resize(in.count(occupancy_row_bytes));
  for (occupancy_row& x : r.occupancy) {
    x.feature = static_cast<std::uint32_t>(in.i32());
    x.value = in.i64();
    x.steps = in.i64();
    x.phase = static_cast<std::uint32_t>(in.i32());
  }
  r.phase_rewards.resize(in.count(phase_reward_bytes));
  for (phase_reward& x : r.phase_rewards) {
    x.first_reward_step = in.i64();
    x.late_reward = in.f64();
    x.late_steps = in.i64();
  }
  r.reports.resize(in.count(2 * sizeof(std::uint64_t)));
  for (learner_report& x : r.reports) {
    x.step = in.i64();
    x.tables.resize(in.count(3 * sizeof(std::uint64_t)));
    for (report_table& t : x.tables) {
      t.name = in.text();
      t.columns.resize(in.count(sizeof(std::uint64_t)));
      for (std::string& column : t.columns) column = in.text();
      t.rows.resize(in.count(sizeof(std::uint64_t)));
      for (std::string& row : t.rows) row = in.text();
    }
  }
  if (!in.at_end()) throw std::runtime_error("it has bytes after its last field");
  return r;
}

namespace {

/// Removes `file` when it is a regular file: what imrl wrote is, while a link or a folder under the
/// same name is someone else's (fs::remove would take a link away, and a folder is never imrl's).
void remove_written_file(const fs::path& file) {
  std::error_code ec;
  if (fs::is_regular_file(fs::symlink_status(file, ec))) fs::remove(file);
}

/// Whether `name` is a file of the result set that write_run_directory writes into the run
/// directory (the learner's reports by their form: their tables' names are the learner's).
bool is_result_file(const std::string& name) {
  return std::ranges::find(run_directory_files, name) != run_directory_files.end() || is_learner_report_file(name);
}

/// Removes what a writer killed mid-write can leave: the hidden temporaries of write_file_atomically
/// (where the file system has no unnamed files), only in the folders imrl writes and only for the
/// files it writes there: the result files in the run directory, anything in the store's own
/// folders. A folder that is a link is not entered, and nothing under the user's folders is looked at.
void remove_stale_temporaries(const fs::path& dir, const manifest& m) {
  std::vector<fs::path> stale;
  const auto collect = [&](const fs::path& folder, const auto& is_ours) {
    std::error_code ec;
    if (!fs::is_directory(fs::symlink_status(folder, ec))) return;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string written_for = temporary_written_for(it->path().filename().string());
      if (!written_for.empty() && is_ours(written_for)) stale.push_back(it->path());
    }
  };
  collect(dir, is_result_file);
  const auto anything = [](const std::string&) { return true; };
  collect(store_dir(dir), anything);
  collect(shards_dir(dir), anything);
  if (std::error_code ec; fs::is_directory(fs::symlink_status(store_dir(dir) / "runs", ec)))
    for (const experiment& e : m.variants) collect(store_dir(dir) / "runs" / e.variant, anything);
  for (const fs::path& file : stale) remove_written_file(file);
}

/// The learner's reports that the earlier sweep wrote, as its provenance.json lists them: a user's
/// learner_budget.csv has a name of the same form, so the form alone does not make a file imrl's.
std::vector<fs::path> earlier_learner_reports(const fs::path& dir) {
  const fs::path provenance_file = dir / "provenance.json";
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(provenance_file, ec))) return {};
  const json provenance = json::parse(read_whole_file(provenance_file), nullptr, false);
  std::vector<fs::path> reports;
  for (const json& name : member_or(provenance, "learner_reports", json::array()))
    // A name, never a path: a damaged provenance.json cannot point anywhere else.
    if (name.is_string() && is_learner_report_file(name.get<std::string>()))
      reports.push_back(dir / name.get<std::string>());
  return reports;
}

/// The figures and comparison of an earlier sweep, which the plotting and comparison scripts wrote
/// (imrl_plot.py, imrl_compare.py), by the names they give them. A figures folder that is a link
/// leads somewhere else, whose files are not the sweep's.
void remove_earlier_figures(const fs::path& dir) {
  for (const char* file : {"comparison.md", "comparison.json"}) remove_written_file(dir / file);
  const fs::path figures = dir / "figures";
  std::error_code ec;
  if (!fs::is_directory(fs::symlink_status(figures, ec))) return;
  constexpr std::array<std::string_view, 4> drawn_names{"fig2-intrinsic", "fig3-steps-to-event", "fig4-option-use",
                                                        "compare-"};
  std::vector<fs::path> drawn;
  for (fs::directory_iterator it(figures, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const std::string extension = it->path().extension().string();
    if (std::ranges::any_of(drawn_names, [&](std::string_view drawn_name) { return name.starts_with(drawn_name); }) &&
        (extension == ".png" || extension == ".svg"))
      drawn.push_back(it->path());
  }
  for (const fs::path& file : drawn) remove_written_file(file);
}

} // namespace

run_store run_store::create(const fs::path& dir, const manifest& m, std::string command, std::string started_at) {
  preparing(dir, [&] {
    fs::create_directories(dir);
    // Read before provenance.json goes with the other result files.
    const std::vector<fs::path> reports = earlier_learner_reports(dir);
    // remove_all takes a link away without following it. The lock file stays: the caller holds
    // the lock on it, and a new file in its place would be free for a second sweep to lock.
    if (std::error_code ec; fs::is_directory(fs::symlink_status(store_dir(dir), ec))) {
      for (const fs::directory_entry& entry : fs::directory_iterator(store_dir(dir)))
        if (entry.path().filename() != lock_file_name) fs::remove_all(entry.path());
    } else {
      fs::remove_all(store_dir(dir));
    }
    for (const char* file : run_directory_files) remove_written_file(dir / file);
    for (const fs::path& file : reports) remove_written_file(file);
    remove_earlier_figures(dir);
    remove_stale_temporaries(dir, m);
  });
  make_record_folders(dir, m);
  const json plugins = plugin_identities(m);
  write_sweep(dir, new_sweep(m, plugins, command, started_at));
  return run_store(dir, std::move(command), std::move(started_at), {}, shared_run_fingerprint(m, plugins));
}

run_store run_store::join(const fs::path& dir, const manifest& m, shard part, std::string command,
                          std::string started_at) {
  preparing(dir, [&] { fs::create_directories(dir); });
  make_store_folder(dir, "shards");
  // The first shard to come names the sweep; every other one is checked against it. Nothing else
  // is written to sweep.json while shards run, so no shard's write can undo another's.
  const json plugins = plugin_identities(m);
  json sweep = new_sweep(m, plugins, command, started_at);
  sweep["shards"] = part.count;
  if (!create_file_atomically(sweep_file(dir), sweep.dump(2) + "\n")) {
    sweep = read_sweep(dir);
    if (const std::string found = listed_differences(sweep, m, plugins); !found.empty())
      throw user_error("shard.mismatch",
                       fmt::format("shard {}/{} refused: the sweep in {} was started with other values ({}); run "
                                   "every shard with the same manifest, --set and --seeds options, the same imrl "
                                   "and the same plugin files, or give this sweep another --out",
                                   part.index, part.count, dir.string(), found));
    const json stored_count = member_or(sweep, "shards", json(std::size_t{0}));
    if (stored_count != 0 && stored_count != part.count)
      throw user_error("shard.count_mismatch",
                       fmt::format("shard {}/{} refused: the sweep in {} is split into {} shards, not {}; use "
                                   "--shard K/{}",
                                   part.index, part.count, dir.string(), stored_count.dump(), part.count,
                                   stored_count.dump()));
  }
  make_record_folders(dir, m);

  // This shard's own record, for provenance and `imrl status`: only this shard writes it.
  const fs::path record = shards_dir(dir) / fmt::format("{}.json", part.index);
  json previous = json::object();
  std::error_code ec;
  if (fs::is_regular_file(record, ec)) previous = json::parse(read_whole_file(record), nullptr, false);
  json starts = member_or(previous, "started_at", json::array());
  starts.push_back(started_at);
  write_file_atomically(
      record,
      json{{"shard", part.index}, {"count", part.count}, {"command", command}, {"started_at", starts}}.dump(2) + "\n");
  return run_store(dir, member_or(sweep, "command", "").get<std::string>(),
                   member_or(sweep, "started_at", "").get<std::string>(), {}, shared_run_fingerprint(m, plugins));
}

json run_store::recorded_sweep(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_regular_file(sweep_file(dir), ec))
    throw user_error("run.not_resumable",
                     fmt::format("{} holds no sweep ({}/sweep.json is missing): give the run directory that "
                                 "`imrl run` or its shards wrote",
                                 dir.string(), run_store_folder));
  return read_sweep(dir);
}

run_store run_store::open(const fs::path& dir, const manifest& m) {
  json sweep = recorded_sweep(dir);
  const json plugins = plugin_identities(m);
  if (const std::string found = listed_differences(sweep, m, plugins); !found.empty())
    throw user_error("run.resume_mismatch",
                     fmt::format("cannot read the runs of {}: they were run with other values than these ({}); "
                                 "the plugin files here must be those the runs used",
                                 dir.string(), found));
  std::vector<std::string> resumes;
  for (const json& at : member_or(sweep, "resumed_at", json::array()))
    if (at.is_string()) resumes.push_back(at.get<std::string>());
  run_store store(dir, member_or(sweep, "command", "").get<std::string>(),
                  member_or(sweep, "started_at", "").get<std::string>(), std::move(resumes),
                  shared_run_fingerprint(m, plugins));
  store.shard_count_ = member_or(sweep, "shards", json(std::size_t{1})).get<std::size_t>();
  store.shards_ = read_shards(dir);
  return store;
}

run_store run_store::resume(const fs::path& dir, const manifest& m, std::string resumed_at) {
  std::error_code ec;
  if (!fs::is_regular_file(sweep_file(dir), ec))
    throw user_error("run.not_resumable",
                     fmt::format("nothing to resume in {}: it holds no sweep state ({}/sweep.json); run without "
                                 "--resume to start the sweep there",
                                 dir.string(), run_store_folder));
  json sweep = read_sweep(dir);
  const json plugins = plugin_identities(m);
  if (const std::string found = listed_differences(sweep, m, plugins); !found.empty())
    throw user_error("run.resume_mismatch",
                     fmt::format("cannot resume {}: its sweep was started with other values ({}); resume it with "
                                 "the manifest and --set/--seeds options it was started with, or start it over "
                                 "with --force",
                                 dir.string(), found));
  preparing(dir, [&] { remove_stale_temporaries(dir, m); });
  make_record_folders(dir, m);
  std::vector<std::string> resumes;
  for (const json& at : member_or(sweep, "resumed_at", json::array()))
    if (at.is_string()) resumes.push_back(at.get<std::string>());
  resumes.push_back(std::move(resumed_at));
  sweep["resumed_at"] = resumes;
  write_sweep(dir, sweep);
  return run_store(dir, member_or(sweep, "command", "").get<std::string>(),
                   member_or(sweep, "started_at", "").get<std::string>(), std::move(resumes),
                   shared_run_fingerprint(m, plugins));
}

std::optional<std::size_t> run_store::saved_runs(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_regular_file(sweep_file(dir), ec)) return std::nullopt;
  std::size_t n = 0;
  for (fs::recursive_directory_iterator it(store_dir(dir) / "runs", ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".run") ++n;
  return n;
}

fs::path run_store::record_path(const manifest& m, std::size_t variant_index, std::uint64_t seed) const {
  return store_dir(dir_) / "runs" / m.variants.at(variant_index).variant / fmt::format("{}.run", seed);
}

bool run_store::holds(const manifest& m, std::size_t variant_index, std::uint64_t seed) const {
  std::error_code ec;
  return fs::exists(fs::symlink_status(record_path(m, variant_index, seed), ec));
}

std::optional<run_result> run_store::load(const manifest& m, std::size_t variant_index, std::uint64_t seed) const {
  const fs::path file = record_path(m, variant_index, seed);
  std::error_code ec;
  // The entry itself, not what a link names: a dangling link is a damaged record too.
  if (!fs::exists(fs::symlink_status(file, ec))) return std::nullopt;
  const std::string& variant = m.variants[variant_index].variant;
  try {
    run_result r = decode_run(read_store_file(file), variant, seed, fingerprint(m, variant_index, seed));
    r.variant_index = variant_index;
    return r;
  } catch (const user_error&) {
    throw;
  } catch (const record_of_another_run& e) {
    throw user_error("run.foreign_record",
                     fmt::format("the record of variant {} seed {} ({}) is not this sweep's: it was saved for a run "
                                 "with fingerprint {}, and this sweep's variant {} seed {} has fingerprint {} (another "
                                 "manifest, --set, or plugin files); delete it, and --resume runs that run again",
                                 variant, seed, file.string(), e.found.substr(0, shown_fingerprint), variant, seed,
                                 e.expected.substr(0, shown_fingerprint)));
  } catch (const std::runtime_error& e) {
    throw user_error("run.damaged_record",
                     fmt::format("the record of variant {} seed {} ({}) cannot be read back: {}; delete it, and "
                                 "--resume runs that run again",
                                 variant, seed, file.string(), e.what()));
  }
}

void run_store::save(const manifest& m, const run_result& r) const {
  // Buffers per thread, as long as the longest record they have held.
  thread_local std::string buffer, packed;
  // A run saved already (by a task that was requeued, or two shards given the same index) keeps
  // its first record: both are records of the same run.
  static_cast<void>(
      create_file_atomically(record_path(m, r.variant_index, r.seed),
                             pack_record_into(packed, encode_run_into(buffer, r, m.variants.at(r.variant_index).variant,
                                                                      fingerprint(m, r.variant_index, r.seed)))));
}

std::string run_store::fingerprint(const manifest& m, std::size_t variant_index, std::uint64_t seed) const {
  return sha256_hex(json::array({shared_run_fingerprint_, m.variants.at(variant_index).variant, seed}).dump());
}

namespace {

// Who holds the lock is written over the lock file's first bytes, always this many: the shards of
// a sweep hold it together and each writes itself there, and a write of one fixed size leaves one
// whole line, never the tail of a longer one after a shorter one.
constexpr std::size_t holder_size = 512;

std::string this_host() {
  std::array<char, 256> name{};
  if (::gethostname(name.data(), name.size() - 1) != 0) return "an unknown host";
  return name.data();
}

/// The holder as the lock file names it, "process 1234 on node7 (imrl run --shard 2/4)".
std::string holder_of(int fd) {
  std::string bytes(holder_size, '\0');
  const ssize_t n = ::pread(fd, bytes.data(), bytes.size(), 0);
  bytes.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  const json holder = json::parse(bytes, nullptr, false);
  if (!holder.is_object() || !holder.contains("pid") || !holder["pid"].is_number_integer())
    return "another process (it has not written its name yet)";
  return fmt::format("process {} on {} ({})", holder["pid"].get<long long>(), holder.value("host", "?"),
                     holder.value("writer", "?"));
}

} // namespace

run_directory_lock run_directory_lock::take(const fs::path& dir, sharing how, std::string_view writer) {
  preparing(dir, [&] { fs::create_directories(dir); });
  make_store_folder(dir, {});
  const fs::path file = dir / run_store_folder / lock_file_name;
  // Read and write for everyone the umask allows, as the store's other files: the shards of one
  // sweep may run as users of one group, and each must open the lock file to share it.
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0666);
  if (fd < 0)
    throw user_error("io.write", fmt::format("cannot lock the run directory {}: {}: {}", dir.string(), file.string(),
                                             std::strerror(errno)));
  run_directory_lock lock(fd);
  struct stat info {};
  if (::fstat(fd, &info) != 0 || !not_a_regular_file(info).empty())
    throw user_error("io.write", fmt::format("cannot lock the run directory {}: {}: {}", dir.string(), file.string(),
                                             not_a_regular_file(info)));
  int taken = 0;
  do {
    taken = ::flock(fd, (how == sharing::alone ? LOCK_EX : LOCK_SH) | LOCK_NB);
  } while (taken != 0 && errno == EINTR);
  if (taken != 0) {
    if (errno == EWOULDBLOCK)
      throw user_error(
          "run.locked",
          fmt::format("the run directory {} is being written by {}: {}; wait until it ends, or give this sweep "
                      "another --out",
                      dir.string(), holder_of(fd),
                      how == sharing::alone
                          ? "one sweep writes into a run directory at a time (the shards of one sweep together)"
                          : "only the shards of one sweep write into a run directory together"));
    // A file system without locks (Lustre mounted without -o flock, say): the sweep runs unlocked,
    // and the runs' fingerprints still keep another sweep's records out of this one's results.
    lock.unsupported_ = std::strerror(errno);
    return lock;
  }
  std::string holder = json{{"pid", ::getpid()}, {"host", this_host()}, {"writer", std::string(writer)}}.dump();
  holder.resize(holder_size - 1, ' ');
  holder.push_back('\n');
  // Who holds it only names the holder in a refusal: a lock whose name cannot be written holds all the same.
  static_cast<void>(::pwrite(fd, holder.data(), holder.size(), 0));
  return lock;
}

run_directory_lock::run_directory_lock(run_directory_lock&& other) noexcept
    : fd_(other.fd_), unsupported_(std::move(other.unsupported_)) {
  other.fd_ = -1;
}

run_directory_lock::~run_directory_lock() {
  // Closing the last descriptor of the lock file releases the lock.
  if (fd_ >= 0) ::close(fd_);
}

} // namespace imrl::runtime
