#include "event_novelty.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>

namespace {

std::unique_ptr<imrl::motivation> make(double beta) {
  const imrl::environment_spec spec;
  return imrl::event_novelty::descriptor().make_motivation({{"beta", beta}}, imrl::motivation_context{spec});
}

imrl::transition with_events(std::uint64_t bits) {
  imrl::transition t;
  t.events = imrl::event_set(bits);
  return t;
}

TEST(EventNovelty, DescriptorReadsNoObservation) {
  const auto& d = imrl::event_novelty::descriptor();
  EXPECT_EQ(d.kind, imrl::plugin_kind::motivation);
  EXPECT_STREQ(d.id, "imrl/event-novelty-v1");
  EXPECT_EQ(d.reads, imrl::observation_parts::none);
  EXPECT_TRUE(d.needs.empty());
}

TEST(EventNovelty, EachEventEarnsBetaOverTheRootOfItsCount) {
  const auto m = make(2.0);
  EXPECT_DOUBLE_EQ(m->reward(with_events(0)), 0.0);
  EXPECT_DOUBLE_EQ(m->reward(with_events(0b1)), 2.0);                          // N(0) = 1
  EXPECT_DOUBLE_EQ(m->reward(with_events(0b1)), 2.0 / std::sqrt(2.0));         // N(0) = 2
  EXPECT_DOUBLE_EQ(m->reward(with_events(0b101)), 2.0 / std::sqrt(3.0) + 2.0); // N(0) = 3, N(2) = 1
  EXPECT_DOUBLE_EQ(m->reward(with_events(0b1)), 1.0);                          // N(0) = 4
  m->reset();
  EXPECT_DOUBLE_EQ(m->reward(with_events(0b100)), 2.0);
}

TEST(EventNovelty, RefusesANegativeBeta) { EXPECT_THROW(make(-1.0), std::invalid_argument); }

} // namespace
