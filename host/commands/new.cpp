// imrl new KIND NAME [DIR]: a plugin skeleton that builds and passes the conformance suite.
#include "host.hpp"

#include <imrl/runtime/results.hpp>
#include <imrl/version.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <utility>

namespace imrl::host {

namespace {

namespace fs = std::filesystem;

struct new_settings {
  std::string kind;
  std::string name;
  std::string dir;
};

/// The plugin's names: `name_` for C++ and CMake (my_signal), and its id (mylab/my-signal-v1).
struct plugin_names {
  std::string snake;
  std::string id;
};

plugin_names names_of(const std::string& given) {
  const std::size_t slash = given.find('/');
  const std::string space = slash == std::string::npos ? "local" : given.substr(0, slash);
  const std::string name = slash == std::string::npos ? given : given.substr(slash + 1);
  const auto word = [](const std::string& w) {
    return !w.empty() && w[0] >= 'a' && w[0] <= 'z' && std::all_of(w.begin(), w.end(), [](char c) {
      return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
    });
  };
  if (!word(space) || !word(name))
    throw runtime::user_error(
        "new.name", fmt::format("'{}' is not a plugin name: give NAME or NAMESPACE/NAME in lowercase letters, "
                                "digits, '-' and '_', starting with a letter, e.g. mylab/event-bonus",
                                given));
  plugin_names n;
  n.snake = name;
  std::replace(n.snake.begin(), n.snake.end(), '-', '_');
  std::string dashed = name;
  std::replace(dashed.begin(), dashed.end(), '_', '-');
  n.id = fmt::format("{}/{}-v1", space, dashed);
  return n;
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw runtime::user_error("new.templates",
                              fmt::format("cannot read the template {}: reinstall imrl", file.string()));
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string substituted(std::string text, const std::vector<std::pair<std::string, std::string>>& words) {
  for (const auto& [key, value] : words)
    for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + value.size()))
      text.replace(at, key.size(), value);
  return text;
}

/// The file a template writes, relative to the new folder: its path without ".in", with the
/// source file "plugin.cpp" named after the plugin.
fs::path target_of(const fs::path& relative, const std::string& snake) {
  fs::path out = relative.parent_path() / relative.stem();
  if (out == "plugin.cpp") out = snake + ".cpp";
  return out;
}

/// Where find_package(imrl) finds this host's package, when it is installed.
std::string prefix_hint() {
  const fs::path root = install_root();
  for (const char* libdir : {"lib", "lib64", "lib/x86_64-linux-gnu"})
    if (fs::exists(root / libdir / "cmake" / "imrl" / "imrl-config.cmake")) return root.string();
  return "<the prefix where imrl is installed>";
}

} // namespace

command_action add_new_command(CLI::App& app) {
  auto s = std::make_shared<new_settings>();
  CLI::App* cmd = app.add_subcommand("new", "Write a plugin skeleton that builds and passes the conformance suite");
  cmd->add_option("kind", s->kind, "environment, learner, motivation or representation")
      ->required()
      ->check(CLI::IsMember({"environment", "learner", "motivation", "representation"}));
  cmd->add_option("name", s->name, "NAME or NAMESPACE/NAME, e.g. mylab/event-bonus (the id gets -v1)")->required();
  cmd->add_option("dir", s->dir, "Folder to write (default: ./NAME); must not exist or be empty");
  return [cmd, s]() -> int {
    if (!*cmd) return -1;
    const plugin_names names = names_of(s->name);
    const fs::path dir = s->dir.empty() ? fs::path(names.snake) : fs::path(s->dir);
    if (fs::exists(dir) && !(fs::is_directory(dir) && fs::is_empty(dir)))
      throw runtime::user_error(
          "new.exists", fmt::format("{} already exists and is not an empty folder; choose another DIR", dir.string()));
    const fs::path templates = data_file("templates");
    const std::vector<std::pair<std::string, std::string>> words{
        {"@IMRL_NAME@", names.snake},
        {"@IMRL_ID@", names.id},
        {"@IMRL_KIND@", s->kind},
        {"@IMRL_VERSION@", fmt::format("{}.{}", IMRL_VERSION_MAJOR, IMRL_VERSION_MINOR)}};
    std::vector<fs::path> written;
    for (const fs::path& source_dir : {templates / "common", templates / s->kind}) {
      if (!fs::is_directory(source_dir))
        throw runtime::user_error("new.templates",
                                  fmt::format("the templates are missing ({}): reinstall imrl", source_dir.string()));
      std::vector<fs::path> files;
      for (const auto& entry : fs::recursive_directory_iterator(source_dir))
        if (entry.is_regular_file() && entry.path().extension() == ".in") files.push_back(entry.path());
      std::sort(files.begin(), files.end());
      for (const fs::path& file : files) {
        const fs::path out = dir / target_of(fs::relative(file, source_dir), names.snake);
        fs::create_directories(out.parent_path());
        runtime::write_file_atomically(out, substituted(read_text(file), words));
        written.push_back(out);
      }
    }
    fmt::print("imrl new: wrote the {} plugin {} in {}:\n", s->kind, names.id, dir.string());
    for (const fs::path& file : written)
      fmt::print("  {}\n", file.string());
    const std::string build = (dir / "build").string();
    fmt::print(
        "Build it, run its conformance test, and check it:\n"
        "  cmake -S {0} -B {1} -DCMAKE_PREFIX_PATH={2}\n"
        "  cmake --build {1}\n"
        "  ctest --test-dir {1} --output-on-failure\n"
        "  imrl check {1}/imrl_{3}.so\n"
        "Then name it in a manifest, with \"plugin_path\": [\"{1}\"] (docs/writing-a-plugin.md in the imrl sources).\n",
        dir.string(), build, prefix_hint(), names.snake);
    return exit_ok;
  };
}

} // namespace imrl::host
