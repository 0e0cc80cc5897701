#pragma once
// The checks, one function each; suite.cpp lists them in the catalogue. Each runs inside its own
// child process (isolation.hpp) and returns its verdict.

#include "context.hpp"

namespace imrl::conformance::detail {

// Every kind (checks_plugin.cpp).
child_outcome plugin_load(check_context& ctx);
child_outcome plugin_exports(check_context& ctx);
child_outcome plugin_descriptor_fields(check_context& ctx);
child_outcome plugin_id(check_context& ctx);
child_outcome params_defaults(check_context& ctx);
child_outcome params_rejected(check_context& ctx);
child_outcome params_bounds(check_context& ctx);
child_outcome lifecycle_leak(check_context& ctx);
child_outcome lifecycle_independent(check_context& ctx);
child_outcome lifecycle_threads(check_context& ctx);

// Environments (checks_environment.cpp).
child_outcome environment_spec_fields(check_context& ctx);
child_outcome environment_observations(check_context& ctx);
child_outcome environment_events(check_context& ctx);
child_outcome environment_rewards(check_context& ctx);
child_outcome environment_determinism(check_context& ctx);
child_outcome environment_seeding(check_context& ctx);
child_outcome environment_invalid_action(check_context& ctx);
child_outcome environment_step_before_reset(check_context& ctx);
child_outcome environment_episode_end(check_context& ctx);

// Motivation signals (checks_motivation.cpp).
child_outcome motivation_finite(check_context& ctx);
child_outcome motivation_determinism(check_context& ctx);
child_outcome motivation_reset(check_context& ctx);
child_outcome motivation_no_event(check_context& ctx);
child_outcome motivation_predictor(check_context& ctx);

// Learners (checks_learner.cpp).
child_outcome learner_actions(check_context& ctx);
child_outcome learner_determinism(check_context& ctx);
child_outcome learner_evaluation(check_context& ctx);
child_outcome learner_predictor(check_context& ctx);
child_outcome learner_environments(check_context& ctx);

// Representations (checks_representation.cpp).
child_outcome representation_determinism(check_context& ctx);
child_outcome representation_bounds(check_context& ctx);
child_outcome representation_frozen(check_context& ctx);
child_outcome representation_reset(check_context& ctx);

} // namespace imrl::conformance::detail
