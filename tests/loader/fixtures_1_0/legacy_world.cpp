// A world built against the 1.0 SDK (tests/loader/sdk-1.0): see legacy_line.hpp for its rules.
#include "legacy_line.hpp"

#include <imrl/plugin.hpp>

#include <array>
#include <stdexcept>

namespace {

class legacy_world final : public imrl::environment {
public:
  legacy_world() {
    spec_.state_count = legacy::cells;
    spec_.action_count = 3;
    spec_.action_names = {"left", "right", "stay"};
    spec_.features = {{"cell", 0.0, legacy::cells - 1.0}, {"twice", 0.0, 2.0 * (legacy::cells - 1)}};
    spec_.events = {"moved", "end"};
  }

  const imrl::environment_spec& spec() const noexcept override { return spec_; }

  imrl::observation reset(std::optional<std::uint64_t>) override {
    cell_ = 0;
    steps_ = 0;
    running_ = true;
    return view();
  }

  imrl::step_result step(imrl::action_id action) override {
    if (!running_) throw std::logic_error("legacy world: step() before reset() or after the episode ended");
    if (action < 0 || action >= spec_.action_count)
      throw std::invalid_argument("legacy world: action " + std::to_string(action) + " is not 0, 1 or 2");
    const imrl::state_id before = cell_;
    cell_ = legacy::next_cell(cell_, action);
    ++steps_;
    imrl::step_result r{view(), 0.5 + static_cast<double>(cell_), {}, cell_ == legacy::cells - 1, false};
    r.truncated = !r.terminated && steps_ == legacy::episode_limit;
    if (cell_ != before) r.events.insert(legacy::moved_event);
    if (r.terminated) r.events.insert(legacy::end_event);
    running_ = !r.terminated && !r.truncated;
    return r;
  }

private:
  imrl::observation view() {
    features_ = {static_cast<double>(cell_), 2.0 * static_cast<double>(cell_)};
    return {cell_, features_};
  }

  imrl::environment_spec spec_;
  imrl::state_id cell_ = 0;
  std::int64_t steps_ = 0;
  bool running_ = false;
  std::array<double, 2> features_{};
};

const imrl::plugin_descriptor& descriptor() {
  static const imrl::plugin_descriptor d = [] {
    imrl::plugin_descriptor p;
    p.kind = imrl::plugin_kind::environment;
    p.id = "legacy/world-v1";
    p.version = "1.0.0";
    p.summary = "A row of six cells, built against ABI 1.0";
    p.make_environment = [](const nlohmann::json&) -> std::unique_ptr<imrl::environment> {
      return std::make_unique<legacy_world>();
    };
    return p;
  }();
  return d;
}

} // namespace

IMRL_PLUGIN(descriptor())
