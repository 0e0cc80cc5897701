#pragma once
/// The one Python interpreter of the process, and the GIL held from any thread.

#include <pybind11/pybind11.h>

namespace imrl::python_signal {

/// Starts the interpreter unless one runs already (the plugin loaded inside a Python process), once
/// per process; it is never finalized (numpy cannot be initialized twice). Throws std::runtime_error
/// when Python cannot start.
void start_interpreter();

/// Holds the GIL on this thread for its lifetime. Each thread gets one Python thread state, kept
/// until the thread ends, so that taking the GIL costs a fraction of a microsecond instead of a
/// thread state's creation. Does nothing on a thread that holds the GIL already.
class gil_hold {
public:
  gil_hold();
  ~gil_hold();
  gil_hold(const gil_hold&) = delete;
  gil_hold& operator=(const gil_hold&) = delete;

private:
  PyThreadState* state_ = nullptr;
};

} // namespace imrl::python_signal
