#include "write_all.hpp"

#include <imrl/runtime/errors.hpp>
#include <imrl/runtime/results.hpp>

#include <fmt/format.h>

#include <atomic>
#include <cerrno>
#include <fcntl.h>
#include <system_error>
#include <unistd.h>

namespace imrl::runtime {

bool write_all(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
  return true;
}

namespace {

namespace fs = std::filesystem;

/// Closes a file descriptor on every path out of a scope.
class descriptor {
public:
  explicit descriptor(int fd) noexcept : fd_(fd) {}
  ~descriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  descriptor(const descriptor&) = delete;
  descriptor& operator=(const descriptor&) = delete;
  [[nodiscard]] int get() const noexcept { return fd_; }
  [[nodiscard]] bool valid() const noexcept { return fd_ >= 0; }

private:
  int fd_;
};

using producer = std::function<void(const content_sink&)>;

/// Everything `produce` gives, then fsync; false with errno set when a write or the fsync fails.
bool write_and_sync(int fd, const producer& produce) {
  int error = 0;
  produce([&](std::string_view piece) {
    if (error == 0 && !write_all(fd, piece)) error = errno;
  });
  if (error != 0) {
    errno = error;
    return false;
  }
  return ::fsync(fd) == 0;
}

[[noreturn]] void write_failed(const fs::path& file, int error) {
  throw user_error("io.write",
                   fmt::format("cannot write {}: {}", file.string(), std::generic_category().message(error)));
}

fs::path folder_of(const fs::path& file) { return file.has_parent_path() ? file.parent_path() : fs::path("."); }

constexpr std::string_view temporary_infix = ".tmp-";

/// A hidden name beside `file`, unique within this process and among processes.
fs::path hidden_temporary(const fs::path& file) {
  static std::atomic<std::uint64_t> serial{0};
  return folder_of(file) / fmt::format(".{}{}{}-{}", file.filename().string(), temporary_infix, ::getpid(), serial++);
}

/// Whether `text` is a decimal number: a process id or a serial of hidden_temporary.
bool is_number(std::string_view text) {
  return !text.empty() && text.find_first_not_of("0123456789") == std::string_view::npos;
}

/// Writes through an unnamed file that is linked under `file` once complete; false when the file
/// system (or a missing /proc) does not allow it, and nothing was written.
bool write_unnamed(const fs::path& file, const producer& contents) {
  const descriptor fd(::open(folder_of(file).c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666));
  if (!fd.valid() || !write_and_sync(fd.get(), contents)) return false;
  const std::string self = fmt::format("/proc/self/fd/{}", fd.get());
  if (::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, file.c_str(), AT_SYMLINK_FOLLOW) == 0) return true;
  if (errno != EEXIST) return false;
  // The name is taken by the old file: name the new one, complete already, and rename it over.
  const fs::path temporary = hidden_temporary(file);
  if (::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, temporary.c_str(), AT_SYMLINK_FOLLOW) != 0) return false;
  if (::rename(temporary.c_str(), file.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    write_failed(file, error);
  }
  return true;
}

} // namespace

std::string temporary_written_for(std::string_view name) {
  const std::size_t infix = name.rfind(temporary_infix);
  if (!name.starts_with('.') || infix == std::string_view::npos || infix < 2) return "";
  const std::string_view numbers = name.substr(infix + temporary_infix.size());
  const std::size_t dash = numbers.find('-');
  if (dash == std::string_view::npos || !is_number(numbers.substr(0, dash)) || !is_number(numbers.substr(dash + 1)))
    return "";
  return std::string(name.substr(1, infix - 1));
}

bool create_file_atomically(const fs::path& file, std::string_view contents) {
  const producer produce = [contents](const content_sink& sink) { sink(contents); };
  {
    const descriptor fd(::open(folder_of(file).c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666));
    if (fd.valid()) {
      if (!write_and_sync(fd.get(), produce)) write_failed(file, errno);
      const std::string self = fmt::format("/proc/self/fd/{}", fd.get());
      if (::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, file.c_str(), AT_SYMLINK_FOLLOW) == 0) return true;
      if (errno == EEXIST) return false;
    }
  }
  // Without unnamed files: a complete hidden file, hard-linked under the name (link(2), unlike
  // rename(2), never replaces what is there), then unnamed again.
  const fs::path temporary = hidden_temporary(file);
  {
    const descriptor fd(::open(temporary.c_str(), O_CREAT | O_EXCL | O_WRONLY | O_CLOEXEC, 0666));
    if (!fd.valid()) write_failed(file, errno);
    if (!write_and_sync(fd.get(), produce)) {
      const int error = errno;
      ::unlink(temporary.c_str());
      write_failed(file, error);
    }
  }
  const bool linked = ::link(temporary.c_str(), file.c_str()) == 0;
  const int error = errno;
  ::unlink(temporary.c_str());
  if (!linked && error != EEXIST) write_failed(file, error);
  return linked;
}

void write_file_atomically(const fs::path& file, std::string_view contents) {
  write_file_atomically(file, [contents](const content_sink& sink) { sink(contents); });
}

void write_file_atomically(const fs::path& file, const producer& contents) {
  if (write_unnamed(file, contents)) return;
  const fs::path temporary = hidden_temporary(file);
  {
    const descriptor fd(::open(temporary.c_str(), O_CREAT | O_EXCL | O_WRONLY | O_CLOEXEC, 0666));
    if (!fd.valid()) write_failed(file, errno);
    bool written = false;
    try {
      written = write_and_sync(fd.get(), contents);
    } catch (...) {
      ::unlink(temporary.c_str()); // what produced the contents failed: leave nothing behind
      throw;
    }
    if (!written) {
      const int error = errno;
      ::unlink(temporary.c_str());
      write_failed(file, error);
    }
  }
  if (::rename(temporary.c_str(), file.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    write_failed(file, error);
  }
}

} // namespace imrl::runtime
