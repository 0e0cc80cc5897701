#pragma once
// Writing to a file descriptor: the result files (atomic_file.cpp) and the pipes of isolated runs
// (isolation.cpp).

#include <string_view>

namespace imrl::runtime {

/// All of `bytes`, writing again after a short write or EINTR; false with errno set when a write
/// fails.
bool write_all(int fd, std::string_view bytes);

} // namespace imrl::runtime
