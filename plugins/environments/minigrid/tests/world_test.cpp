// The dynamics and the view on small hand-made worlds, each value worked out from Farama's rules
// (docs/minigrid.md): what forward, pickup, drop and toggle do, which events they raise, what the
// agent sees past walls and doors, and the success reward.

#include "world.hpp"

#include <gtest/gtest.h>

#include <array>

namespace imrl::minigrid {
namespace {

/// A 7 x 5 room with outer walls; the agent at (1, 2) facing east.
world room() {
  world w(7, 5);
  for (int x = 0; x < 7; ++x) {
    w.set(x, 0, cell{wall, grey, 0, 0});
    w.set(x, 4, cell{wall, grey, 0, 0});
  }
  for (int y = 0; y < 5; ++y) {
    w.set(0, y, cell{wall, grey, 0, 0});
    w.set(6, y, cell{wall, grey, 0, 0});
  }
  w.place_agent(1, 2, 0);
  w.set_max_steps(10);
  return w;
}

std::uint64_t only(event e) { return std::uint64_t{1} << e; }

/// The encoding of view cell (i, j).
std::array<int, 3> seen(const world& w, int i, int j) {
  image view{};
  w.observe(view);
  const auto k = static_cast<std::size_t>(3 * (7 * i + j));
  return {view[k], view[k + 1], view[k + 2]};
}

TEST(World, ForwardIsBlockedByWallsItemsAndClosedDoorsAndEntersOpenOnes) {
  world w = room();
  w.put_item(2, 2, ball, red);
  EXPECT_EQ(w.step(forward).events, 0U);
  EXPECT_EQ(w.agent_x(), 1) << "a ball blocks the way";
  w.set(2, 2, cell{door, blue, door_closed, 0});
  w.step(forward);
  EXPECT_EQ(w.agent_x(), 1) << "a closed door blocks the way";
  w.set(2, 2, cell{door, blue, door_open, 0});
  w.step(forward);
  EXPECT_EQ(w.agent_x(), 2) << "an open door is entered";
}

TEST(World, PickupTakesAnItemOnlyWithEmptyHandsAndDropNeedsATrulyEmptyCell) {
  world w = room();
  const std::uint8_t k = w.put_item(2, 2, key, yellow);
  EXPECT_EQ(w.step(pickup).events, only(picked_up_key));
  EXPECT_EQ(w.carrying(), k);
  EXPECT_EQ(w.at(2, 2).object, empty);
  w.put_item(2, 2, ball, green);
  EXPECT_EQ(w.step(pickup).events, 0U) << "the hands are full";
  EXPECT_EQ(w.step(drop).events, 0U) << "the cell ahead holds a ball";
  w.step(turn_right); // facing south: (1, 3) is empty
  EXPECT_EQ(w.step(drop).events, only(dropped_key));
  EXPECT_EQ(w.at(1, 3).object, key);
  EXPECT_EQ(w.items()[k].position, w.index(1, 3));
  w.set(1, 3, cell{goal, green, 0, 0});
  w.carry(w.new_item(box, purple));
  EXPECT_EQ(w.step(drop).events, 0U) << "nothing is dropped onto a goal";
}

TEST(World, ALockedDoorOpensOnlyWithAKeyOfItsColourAndAnUnlockedOneFlips) {
  world w = room();
  w.set(2, 2, cell{door, red, door_locked, 0});
  EXPECT_EQ(w.step(toggle).events, 0U);
  w.carry(w.new_item(key, blue));
  EXPECT_EQ(w.step(toggle).events, 0U) << "a blue key does not open a red door";
  world with_red = room();
  with_red.set(2, 2, cell{door, red, door_locked, 0});
  with_red.carry(with_red.new_item(key, red));
  EXPECT_EQ(with_red.step(toggle).events, only(unlocked_door) | only(opened_door));
  EXPECT_EQ(with_red.at(2, 2).state, door_open);
  EXPECT_NE(with_red.carrying(), 0) << "the key stays carried";
  EXPECT_EQ(with_red.step(toggle).events, only(closed_door));
  EXPECT_EQ(with_red.at(2, 2).state, door_closed);
}

TEST(World, ToggleReplacesABoxByItsContents) {
  world w = room();
  const std::uint8_t b = w.put_item(2, 2, box, grey);
  const std::uint8_t k = w.new_item(key, green);
  w.put_in_box(b, k);
  EXPECT_EQ(w.step(toggle).events, only(opened_box));
  EXPECT_EQ(w.at(2, 2).object, key);
  EXPECT_EQ(w.at(2, 2).colour, green);
  EXPECT_EQ(w.items()[b].position, gone);
  EXPECT_EQ(w.items()[k].position, w.index(2, 2));
  w.put_item(3, 1, box, blue);
  w.place_agent(3, 2, 3);
  w.step(toggle);
  EXPECT_EQ(w.at(3, 1).object, empty) << "an empty box vanishes";
}

TEST(World, TheGoalEndsTheEpisodeWithTheRewardOfTheStepsTakenAndLavaWithNone) {
  world w = room();
  w.set(3, 2, cell{goal, green, 0, 0});
  EXPECT_FALSE(w.step(forward).terminated);
  const step_outcome out = w.step(forward);
  EXPECT_TRUE(out.terminated);
  EXPECT_DOUBLE_EQ(out.reward, 1.0 - 0.9 * 2.0 / 10.0);
  EXPECT_EQ(out.events, only(reached_goal) | only(task_success));
  world hot = room();
  hot.set(2, 2, cell{lava, red, 0, 0});
  const step_outcome burnt = hot.step(forward);
  EXPECT_TRUE(burnt.terminated);
  EXPECT_EQ(burnt.reward, 0.0);
  EXPECT_EQ(burnt.events, only(entered_lava));
}

TEST(World, TheStepLimitTruncatesAndCanCoincideWithTermination) {
  world w = room();
  w.set_max_steps(2);
  w.set(3, 2, cell{goal, green, 0, 0});
  EXPECT_FALSE(w.step(forward).truncated);
  const step_outcome last = w.step(forward);
  EXPECT_TRUE(last.terminated);
  EXPECT_TRUE(last.truncated);
}

TEST(World, APickupTaskRewardsTakingItsOwnTargetAndNoOtherOfTheSameLook) {
  world w = room();
  const std::uint8_t decoy = w.put_item(2, 2, ball, blue);
  const std::uint8_t target = w.put_item(1, 3, ball, blue);
  w.set_task(task_kind::pickup, target);
  EXPECT_FALSE(w.step(pickup).terminated) << "a blue ball, but not the target";
  EXPECT_EQ(w.carrying(), decoy);
  w.step(turn_left); // north: (1, 1)
  w.step(drop);
  w.step(turn_right);
  w.step(turn_right); // south: the target
  const step_outcome out = w.step(pickup);
  EXPECT_TRUE(out.terminated);
  EXPECT_GT(out.reward, 0.0);
  EXPECT_TRUE(out.events & only(task_success));
}

TEST(World, AnOpenTaskRewardsTheToggleThatLeavesItsDoorOpen) {
  world w = room();
  w.set(2, 2, cell{door, purple, door_closed, 0});
  w.set_task(task_kind::open, w.index(2, 2));
  const step_outcome out = w.step(toggle);
  EXPECT_TRUE(out.terminated);
  EXPECT_DOUBLE_EQ(out.reward, 1.0 - 0.9 * 1.0 / 10.0);
}

TEST(World, WallsAndClosedDoorsBlockSightButAreSeenThemselves) {
  world w(9, 9);
  w.place_agent(4, 7, 3); // facing north: view row j is 6 - j cells ahead
  for (int x = 0; x < 9; ++x) w.set(x, 5, cell{wall, grey, 0, 0});
  w.set(4, 5, cell{door, yellow, door_closed, 0});
  w.put_item(4, 3, key, red);
  EXPECT_EQ(seen(w, 3, 4), (std::array<int, 3>{door, yellow, door_closed})) << "the door two ahead is seen";
  EXPECT_EQ(seen(w, 3, 2), (std::array<int, 3>{unseen, 0, 0})) << "the key behind the closed door is not";
  EXPECT_EQ(seen(w, 3, 5), (std::array<int, 3>{empty, 0, 0}));
  w.set(4, 5, cell{door, yellow, door_open, 0});
  EXPECT_EQ(seen(w, 3, 2), (std::array<int, 3>{key, red, 0})) << "an open door lets sight through";
  w.set_see_through_walls(true);
  w.set(4, 5, cell{wall, grey, 0, 0});
  EXPECT_EQ(seen(w, 3, 2), (std::array<int, 3>{key, red, 0})) << "Empty's rule: every cell is seen";
}

TEST(World, CellsOutsideTheGridAreWallsAndTheAgentsCellShowsWhatItCarries) {
  world w(5, 5);
  w.place_agent(2, 2, 0); // facing east: three cells to the grid's edge
  EXPECT_EQ(seen(w, 3, 4), (std::array<int, 3>{empty, 0, 0})) << "x = 4, the grid's last column";
  EXPECT_EQ(seen(w, 3, 3), (std::array<int, 3>{wall, grey, 0})) << "x = 5 is outside the grid";
  EXPECT_EQ(seen(w, 3, 6), (std::array<int, 3>{empty, 0, 0}));
  w.carry(w.new_item(key, yellow));
  EXPECT_EQ(seen(w, 3, 6), (std::array<int, 3>{key, yellow, 0}));
}

} // namespace
} // namespace imrl::minigrid
