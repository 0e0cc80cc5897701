#include "sdk_1_0.hpp"

#include <utility>

// A 1.0 plugin's objects derive from the 1.0 interfaces, which bear the 1.1 interfaces' names; an
// adapter calls them through the 1.0 declarations of sdk_1_0.hpp. UndefinedBehaviorSanitizer's
// vptr check would take such a call for one on an object of the wrong type, since it compares the
// names of the classes: the calls that go through a 1.0 declaration are exempt from that check
// alone.
#if defined(__clang__) || defined(__GNUC__)
#define IMRL_CALLS_1_0_OBJECT __attribute__((no_sanitize("vptr")))
#else
#define IMRL_CALLS_1_0_OBJECT
#endif

namespace imrl::runtime::sdk_1_0 {

namespace {

imrl::observation upgraded(const observation& o) noexcept { return {o.state, o.features}; }

observation downgraded(const imrl::observation& o) noexcept { return {o.state, o.features}; }

transition downgraded(const imrl::transition& t) noexcept {
  return {downgraded(t.obs), t.action, downgraded(t.next_obs), t.reward_ext, t.reward_int, t.events, t.terminated,
          t.truncated,       t.step};
}

template <class Old, class New> Old& as_1_0(const std::unique_ptr<New>& made) noexcept {
  return *reinterpret_cast<Old*>(made.get());
}

class environment_adapter final : public imrl::environment {
public:
  explicit environment_adapter(std::unique_ptr<imrl::environment> made)
      : made_(std::move(made)), spec_(upgraded_spec(as_1_0<sdk_1_0::environment>(made_))) {}

  const imrl::environment_spec& spec() const noexcept override { return spec_; }

  IMRL_CALLS_1_0_OBJECT imrl::observation reset(std::optional<std::uint64_t> seed) override {
    return upgraded(as_1_0<sdk_1_0::environment>(made_).reset(seed));
  }

  IMRL_CALLS_1_0_OBJECT imrl::step_result step(action_id action) override {
    const sdk_1_0::step_result r = as_1_0<sdk_1_0::environment>(made_).step(action);
    return {upgraded(r.obs), r.reward_ext, r.events, r.terminated, r.truncated};
  }

private:
  IMRL_CALLS_1_0_OBJECT static imrl::environment_spec upgraded_spec(const sdk_1_0::environment& old) {
    const sdk_1_0::environment_spec& s = old.spec();
    imrl::environment_spec spec;
    spec.state_count = s.state_count;
    spec.action_count = s.action_count;
    spec.action_names = s.action_names;
    spec.features = s.features;
    spec.events = s.events;
    return spec;
  }

  std::unique_ptr<imrl::environment> made_;
  imrl::environment_spec spec_; // the 1.0 spec, copied once: a spec is fixed once the world exists
};

class learner_adapter final : public imrl::learner {
public:
  explicit learner_adapter(std::unique_ptr<imrl::learner> made) : made_(std::move(made)) {}

  // An observation passed by reference has the 1.0 layout at its start: these calls need no
  // translation.
  void begin_episode(const imrl::observation& first) override { made_->begin_episode(first); }
  action_id act(const imrl::observation& obs) override { return made_->act(obs); }

  IMRL_CALLS_1_0_OBJECT void observe(const imrl::transition& t) override {
    as_1_0<sdk_1_0::learner>(made_).observe(downgraded(t));
  }

  std::unique_ptr<policy> make_policy(const policy_request& request) const override {
    return made_->make_policy(request);
  }
  const predictor* get_predictor() const noexcept override { return made_->get_predictor(); }
  nlohmann::json report() const override { return made_->report(); }

private:
  std::unique_ptr<imrl::learner> made_;
};

class motivation_adapter final : public imrl::motivation {
public:
  explicit motivation_adapter(std::unique_ptr<imrl::motivation> made) : made_(std::move(made)) {}

  IMRL_CALLS_1_0_OBJECT double reward(const imrl::transition& t) override {
    return as_1_0<sdk_1_0::motivation>(made_).reward(downgraded(t));
  }
  void reset() override { made_->reset(); }

private:
  std::unique_ptr<imrl::motivation> made_;
};

} // namespace

imrl::plugin_descriptor upgraded(const plugin_descriptor& d) {
  imrl::plugin_descriptor host;
  host.abi_major = d.abi_major;
  host.abi_minor = d.abi_minor;
  host.fingerprint = d.fingerprint;
  host.kind = d.kind;
  host.id = d.id;
  host.version = d.version;
  host.summary = d.summary;
  host.params = d.params;
  host.provides = d.provides;
  host.needs = d.needs;
  host.make_environment = d.make_environment;
  host.make_learner = d.make_learner;
  host.make_motivation = d.make_motivation;
  return host;
}

std::unique_ptr<imrl::environment> adapted(std::unique_ptr<imrl::environment> made) {
  if (!made) return nullptr;
  return std::make_unique<environment_adapter>(std::move(made));
}

std::unique_ptr<imrl::learner> adapted(std::unique_ptr<imrl::learner> made) {
  if (!made) return nullptr;
  return std::make_unique<learner_adapter>(std::move(made));
}

std::unique_ptr<imrl::motivation> adapted(std::unique_ptr<imrl::motivation> made) {
  if (!made) return nullptr;
  return std::make_unique<motivation_adapter>(std::move(made));
}

} // namespace imrl::runtime::sdk_1_0
