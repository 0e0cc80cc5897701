#include "none.hpp"

namespace imrl::none {

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::motivation;
    p.id = "imrl/none-v1";
    p.version = "1.0.0";
    p.summary = "No intrinsic reward: the extrinsic-only baseline";
    p.reads = observation_parts::none; // it reads no observation, so it suits any world or layer
    p.make_motivation = [](const nlohmann::json&, const motivation_context&) -> std::unique_ptr<motivation> {
      return std::make_unique<none_motivation>();
    };
    return p;
  }();
  return d;
}

} // namespace imrl::none
