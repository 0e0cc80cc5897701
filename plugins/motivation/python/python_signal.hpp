#pragma once
/// imrl/python-v1: a motivation signal written in Python, run by an interpreter embedded in the
/// plugin (see README.md).

#include <imrl/plugin.hpp>

#include <pybind11/pybind11.h>

#include <string>

namespace imrl::python_signal {

/// The parameters: where the class is, its name, and the keyword arguments it is constructed with.
struct signal_config {
  std::string module; ///< a .py file (absolute, or relative to the working folder) or a module name
  std::string class_name;
  nlohmann::json args; ///< an object
};

/// Reads a complete params object; throws std::invalid_argument for an empty module or class, or
/// args that are not an object.
[[nodiscard]] signal_config config_from_json(const nlohmann::json& params);

struct transition_view;
struct predictor_view;

/// One instance of the Python class, asked for every reward. Python exceptions come out as
/// std::runtime_error whose message is the exception and the line that raised it; a class that
/// cannot be loaded or constructed, as std::invalid_argument.
class python_motivation final : public motivation {
public:
  python_motivation(const signal_config& config, const motivation_context& ctx);
  ~python_motivation() override;
  python_motivation(const python_motivation&) = delete;
  python_motivation& operator=(const python_motivation&) = delete;

  double reward(const transition& t) override;
  void reset() override;

private:
  pybind11::object instance_;
  pybind11::object reward_;
  pybind11::object reset_;
  pybind11::object view_;      // the transition_view handed to reward()
  pybind11::object predictor_; // the predictor_view, or None
  transition_view* view_state_ = nullptr;
  predictor_view* predictor_state_ = nullptr;
};

const plugin_descriptor& descriptor();

} // namespace imrl::python_signal
