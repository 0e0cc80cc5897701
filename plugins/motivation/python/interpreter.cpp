#include "interpreter.hpp"

#include <dlfcn.h>

#include <mutex>
#include <stdexcept>
#include <string>

namespace imrl::python_signal {

namespace {

/// The thread state this thread keeps from its first use of Python to its end.
struct pinned_thread_state {
  PyGILState_STATE previous;
  PyThreadState* state;

  pinned_thread_state() : previous(PyGILState_Ensure()), state(PyEval_SaveThread()) {}
  ~pinned_thread_state() {
    PyEval_RestoreThread(state);
    PyGILState_Release(previous);
  }
  pinned_thread_state(const pinned_thread_state&) = delete;
  pinned_thread_state& operator=(const pinned_thread_state&) = delete;
};

void start_once() {
  // The host loads plugins RTLD_LOCAL, which hides libpython's symbols from the extension modules
  // Python imports (numpy's fail on PyExc_RecursionError): make them global. Never closed.
  Dl_info python_library{};
  if (dladdr(reinterpret_cast<void*>(&Py_IsInitialized), &python_library) != 0 && python_library.dli_fname != nullptr)
    static_cast<void>(dlopen(python_library.dli_fname, RTLD_NOW | RTLD_GLOBAL | RTLD_NOLOAD));
  if (Py_IsInitialized() != 0) return;

  PyConfig config;
  PyConfig_InitPythonConfig(&config);
  config.install_signal_handlers = 0; // SIGINT and SIGTERM stay the host's
  config.parse_argv = 0;
  config.safe_path = 1; // the working directory is not importable unless asked for
  PyStatus status = PyConfig_SetBytesString(&config, &config.program_name, IMRL_PYTHON_EXECUTABLE);
  if (PyStatus_Exception(status) == 0) status = Py_InitializeFromConfig(&config);
  PyConfig_Clear(&config);
  if (PyStatus_Exception(status) != 0)
    throw std::runtime_error(std::string("Python (") + IMRL_PYTHON_EXECUTABLE +
                             ") did not start: " + (status.err_msg != nullptr ? status.err_msg : "no reason given"));
  // os._exit skips every exit handler, so a signal calling it would end the host's whole sweep
  // with status 0 and no result files: in the host's own process it raises instead, failing the
  // signal's run alone. A process the signal forked (multiprocessing ends its children with
  // os._exit) still exits as asked. Only an interpreter the plugin started is changed: inside a
  // user's Python, os._exit stays theirs.
  if (PyRun_SimpleString(R"PY(
import os
def _guard_exit(host=os.getpid(), real_exit=os._exit):
    def _exit(status):
        if os.getpid() != host:
            real_exit(status)
        raise RuntimeError(f"os._exit({status}) was called, which would end imrl's own process and the whole "
                           "sweep; a signal that cannot go on should raise an exception, which fails its run alone")
    return _exit
os._exit = _guard_exit()
del _guard_exit
)PY") != 0)
    throw std::runtime_error("Python started, but guarding os._exit failed");
  // Other threads take the GIL as they need it.
  PyEval_SaveThread();
}

} // namespace

void start_interpreter() {
  static std::once_flag started;
  std::call_once(started, start_once);
}

gil_hold::gil_hold() {
  if (PyGILState_Check() != 0) return;
  thread_local pinned_thread_state pinned;
  state_ = pinned.state;
  PyEval_RestoreThread(state_);
}

gil_hold::~gil_hold() {
  if (state_ != nullptr) PyEval_SaveThread();
}

} // namespace imrl::python_signal
