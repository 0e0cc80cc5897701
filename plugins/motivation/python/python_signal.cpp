#include "python_signal.hpp"

#include "interpreter.hpp"

#include <imrl/param_reader.hpp>

#include <pybind11/eval.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace py = pybind11;

namespace imrl::python_signal {

/// What reward()'s argument `t` reads: the transition under way, valid during the call only.
struct transition_view {
  const transition* t = nullptr;
  const environment_spec* spec = nullptr;
  std::vector<py::str> event_names;
  py::object predictor;

  const transition& current() const {
    if (t == nullptr) throw std::runtime_error("a transition is valid only during the reward() call it is given to");
    return *t;
  }
};

/// t.predictor: the learner's predictor, valid while the signal lives.
struct predictor_view {
  const predictor* model = nullptr;
  const environment_spec* spec = nullptr;

  double event_probability(const py::object& event, state_id state, state_id next) const {
    if (model == nullptr) throw std::runtime_error("the predictor is gone: its signal has been destroyed");
    event_id e = -1;
    if (py::isinstance<py::str>(event)) {
      const auto name = event.cast<std::string>();
      for (std::size_t i = 0; i < spec->events.size(); ++i)
        if (spec->events[i] == name) e = static_cast<event_id>(i);
      if (e < 0) throw py::value_error("no salient event is named '" + name + "'");
    } else {
      e = event.cast<event_id>();
      if (e < 0 || static_cast<std::size_t>(e) >= spec->events.size())
        throw py::value_error("event " + std::to_string(e) + " is not in the catalogue of " +
                              std::to_string(spec->events.size()) + " events");
    }
    return model->event_probability(e, state, next);
  }
};

namespace {

constexpr param_spec schema[] = {
    {.name = "module",
     .type = param_type::string,
     .default_json = "\"\"",
     .unit = "path",
     .description = "The Python file of the signal's class (a .py path, relative to the manifest's folder), or an "
                    "importable module name"},
    {.name = "class",
     .type = param_type::string,
     .default_json = "\"\"",
     .description = "The class, constructed as Class(spec, seed, **args), with methods reward(t) -> float and "
                    "reset()"},
    {.name = "args",
     .type = param_type::object,
     .default_json = "{}",
     .description = "Keyword arguments of the class's constructor"},
};

// Loads the user's class and formats Python errors; run once per process, in a module of its own.
constexpr const char* helper_source = R"PY(
import importlib, importlib.util, os, stat, sys, traceback, types

_files = {}

class ModuleError(Exception):
    """A module file that is not a Python file, said in one line naming it: where it was found
    to be so is no help to the user."""

def check_source(path):
    """Raises ModuleError unless `path` is a regular file of Python source that compiles. The
    file's type comes first: opening a FIFO would wait for a writer forever."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        raise ModuleError(f"there is no file {path}") from None
    except OSError as error:
        raise ModuleError(f"cannot read {path}: {error.strerror}") from None
    if stat.S_ISDIR(mode):
        raise ModuleError(f"{path} is a folder, not a Python file")
    if stat.S_ISFIFO(mode):
        raise ModuleError(f"{path} is a FIFO, not a Python file")
    if not stat.S_ISREG(mode):
        raise ModuleError(f"{path} is not a regular file (a device or a socket), not a Python file")
    try:
        with open(path, "rb") as stream:
            source = stream.read()
    except OSError as error:
        raise ModuleError(f"cannot read {path}: {error.strerror}") from None
    null = source.find(b"\0")
    if null >= 0:
        raise ModuleError(f"{path} is not a Python file: it holds a null byte (at byte {null}), as a binary "
                          "file does")
    try:
        compile(source, path, "exec", dont_inherit=True)
    except SyntaxError as error:
        # Bytes that do not decode are a SyntaxError too, at no place worth naming.
        if error.msg.startswith("(unicode error) "):
            raise ModuleError(f"{path} is not a Python file: it is not text in its encoding "
                              f"({error.msg.removeprefix('(unicode error) ')})") from None
        where = f"line {error.lineno}" + (f", column {error.offset}" if error.offset else "")
        raise ModuleError(f"{path} is not valid Python: {where}: {error.msg}") from None

def load_class(module, name):
    if module.endswith(".py") or os.sep in module:
        path = os.path.abspath(module)
        loaded = _files.get(path)
        if loaded is None:
            check_source(path)
            folder = os.path.dirname(path)
            if folder not in sys.path:
                sys.path.insert(0, folder)
            stem = os.path.splitext(os.path.basename(path))[0]
            spec = importlib.util.spec_from_file_location(stem, path)
            loaded = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(loaded)
            _files[path] = loaded
    else:
        loaded = importlib.import_module(module)
    cls = getattr(loaded, name, None)
    if not isinstance(cls, type):
        classes = sorted(n for n, v in vars(loaded).items() if isinstance(v, type) and v.__module__ == loaded.__name__)
        raise AttributeError(f"{module} has no class {name!r}; its classes: {', '.join(classes) or 'none'}")
    for method in ("reward", "reset"):
        if not callable(getattr(cls, method, None)):
            raise TypeError(f"class {name} of {module} has no method {method}()")
    return cls

def make_spec(state_count, action_count, action_names, events, features, sparse_features):
    return types.SimpleNamespace(
        state_count=state_count, action_count=action_count, action_names=action_names, events=events,
        features=[types.SimpleNamespace(name=n, low=lo, high=hi) for n, lo, hi in features],
        sparse_features=sparse_features)

def describe(kind, value, tb):
    if isinstance(value, ModuleError):
        return str(value)
    message = "".join(traceback.format_exception_only(kind, value)).strip().replace("\n", " ")
    frames = traceback.extract_tb(tb)
    if not frames:
        return message
    last = frames[-1]
    return f"{message} (at {os.path.basename(last.filename)}:{last.lineno} in {last.name}: {(last.line or '').strip()})"
)PY";

py::module_* helper_module = nullptr;

/// The helper module and the view types, and numpy's API: made with the GIL held, before any
/// thread takes it for a signal. (Made later, a thread switch inside an import could leave one
/// thread holding the GIL while it waits for another's initialisation of a static.)
void make_helper() {
  {
    auto m = py::reinterpret_steal<py::module_>(PyModule_New("_imrl_python_signal"));
    if (!m) throw py::error_already_set();
    m.attr("__builtins__") = py::module_::import("builtins");
    py::exec(helper_source, m.attr("__dict__"));

    py::class_<predictor_view>(m, "Predictor", py::module_local())
        .def("event_probability", &predictor_view::event_probability, py::arg("event"), py::arg("state"),
             py::arg("next_state"),
             "P(next_state | state) under the learner's model of the event's option (an event name or index)");

    const auto features = [](const py::object& self, std::span<const double> values) {
      py::array_t<double> array(static_cast<py::ssize_t>(values.size()), values.data(), self);
      py::detail::array_proxy(array.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
      return array;
    };
    py::class_<transition_view>(m, "Transition", py::module_local())
        .def_property_readonly("obs",
                               [features](const py::object& self) {
                                 return features(self, self.cast<const transition_view&>().current().obs.features);
                               })
        .def_property_readonly("next_obs",
                               [features](const py::object& self) {
                                 return features(self, self.cast<const transition_view&>().current().next_obs.features);
                               })
        .def_property_readonly("state", [](const transition_view& v) { return v.current().obs.state; })
        .def_property_readonly("next_state", [](const transition_view& v) { return v.current().next_obs.state; })
        .def_property_readonly("action", [](const transition_view& v) { return v.current().action; })
        .def_property_readonly("reward_ext", [](const transition_view& v) { return v.current().reward_ext; })
        .def_property_readonly("step", [](const transition_view& v) { return v.current().step; })
        .def_property_readonly("terminated", [](const transition_view& v) { return v.current().terminated; })
        .def_property_readonly("truncated", [](const transition_view& v) { return v.current().truncated; })
        .def_property_readonly("events",
                               [](const transition_view& v) {
                                 const event_set events = v.current().events;
                                 py::tuple names(events.size());
                                 py::ssize_t i = 0;
                                 events.for_each([&](event_id e) {
                                   if (static_cast<std::size_t>(e) < v.event_names.size())
                                     names[static_cast<std::size_t>(i++)] = v.event_names[static_cast<std::size_t>(e)];
                                 });
                                 return names;
                               })
        .def_property_readonly("predictor", [](const transition_view& v) { return v.predictor; });
    static_cast<void>(py::array_t<double>(0));
    helper_module = new py::module_(std::move(m)); // lives as long as the interpreter: to process exit
  }
}

/// Starts Python and makes the helper, once per process.
void ensure_ready() {
  static std::once_flag ready;
  std::call_once(ready, [] {
    start_interpreter();
    const PyGILState_STATE previous = PyGILState_Ensure();
    std::string failure;
    try {
      make_helper();
    } catch (const py::error_already_set& e) {
      failure = e.what();
    }
    PyGILState_Release(previous);
    if (!failure.empty()) throw std::runtime_error("imrl/python-v1 could not prepare Python: " + failure);
  });
}

py::module_& helper() { return *helper_module; }

/// The Python error being handled, as one line: the exception and where it was raised.
std::string describe(const py::error_already_set& e) {
  // An error raised by C code (a call's arguments refused) has no traceback.
  const auto or_none = [](const py::object& o) -> py::object { return o ? o : py::none(); };
  try {
    return helper().attr("describe")(or_none(e.type()), or_none(e.value()), or_none(e.trace())).cast<std::string>();
  } catch (const std::exception&) {
    return e.what();
  }
}

py::object spec_object(const environment_spec& env) {
  py::list features;
  for (const feature_spec& f : env.features)
    features.append(py::make_tuple(f.name, f.low, f.high));
  return helper().attr("make_spec")(env.state_count, env.action_count, py::cast(env.action_names), py::cast(env.events),
                                    features, env.sparse_features);
}

} // namespace

signal_config config_from_json(const nlohmann::json& params) {
  const param_reader read("imrl/python-v1", schema, params);
  signal_config config;
  config.module = params.at("module").get<std::string>();
  config.class_name = params.at("class").get<std::string>();
  if (config.module.empty())
    read.reject("parameter 'module' is empty; give the signal's .py file or an importable module name");
  if (config.class_name.empty()) read.reject("parameter 'class' is empty; give the name of the signal's class");
  config.args = params.at("args");
  if (!config.args.is_object()) read.reject("parameter 'args' must be an object, not " + config.args.dump());
  return config;
}

python_motivation::python_motivation(const signal_config& config, const motivation_context& ctx) {
  ensure_ready();
  const gil_hold gil;
  try {
    const py::object cls = helper().attr("load_class")(config.module, config.class_name);
    auto view = std::make_unique<transition_view>();
    view->spec = &ctx.env;
    for (const std::string& name : ctx.env.events)
      view->event_names.emplace_back(name);
    if (ctx.learner_predictor != nullptr) {
      predictor_ = py::cast(predictor_view{ctx.learner_predictor, &ctx.env});
      predictor_state_ = &predictor_.cast<predictor_view&>();
      view->predictor = predictor_;
    } else {
      predictor_ = py::none();
      view->predictor = py::none();
    }
    const py::object kwargs = py::module_::import("json").attr("loads")(config.args.dump());
    const py::tuple positional = py::make_tuple(spec_object(ctx.env), ctx.seed);
    instance_ = py::reinterpret_steal<py::object>(PyObject_Call(cls.ptr(), positional.ptr(), kwargs.ptr()));
    if (!instance_) throw py::error_already_set();
    reward_ = instance_.attr("reward");
    reset_ = instance_.attr("reset");
    view_ = py::cast(std::move(view));
    view_state_ = &view_.cast<transition_view&>();
  } catch (py::error_already_set& e) {
    const std::string reason = describe(e);
    instance_ = reward_ = reset_ = view_ = predictor_ = py::object();
    throw std::invalid_argument("imrl/python-v1: " + config.class_name + " from " + config.module + ": " + reason);
  }
}

python_motivation::~python_motivation() {
  const gil_hold gil;
  if (predictor_state_ != nullptr) predictor_state_->model = nullptr;
  if (view_state_ != nullptr) view_state_->predictor = py::object();
  instance_ = reward_ = reset_ = view_ = predictor_ = py::object();
}

double python_motivation::reward(const transition& t) {
  const gil_hold gil;
  view_state_->t = &t;
  PyObject* result = PyObject_CallOneArg(reward_.ptr(), view_.ptr());
  view_state_->t = nullptr;
  try {
    if (result == nullptr) throw py::error_already_set();
    const auto value = py::reinterpret_steal<py::object>(result);
    const double number = PyFloat_AsDouble(value.ptr());
    if (number == -1.0 && PyErr_Occurred() != nullptr) throw py::error_already_set();
    return number;
  } catch (py::error_already_set& e) {
    throw std::runtime_error(describe(e));
  }
}

void python_motivation::reset() {
  const gil_hold gil;
  try {
    reset_();
  } catch (py::error_already_set& e) {
    throw std::runtime_error(describe(e));
  }
}

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::motivation;
    p.id = "imrl/python-v1";
    p.version = "1.0.0";
    p.summary = "A motivation signal written in Python: a class with reward(t) and reset(), run by an embedded "
                "interpreter";
    p.params = schema;
    p.reads = observation_parts::state_ids | observation_parts::dense_features;
    p.make_motivation = [](const nlohmann::json& params, const motivation_context& ctx) -> std::unique_ptr<motivation> {
      return std::make_unique<python_motivation>(config_from_json(params), ctx);
    };
    return p;
  }();
  return d;
}

} // namespace imrl::python_signal
