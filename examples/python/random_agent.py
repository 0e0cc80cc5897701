#!/usr/bin/env python3
"""A random agent on an imrl world through Gymnasium's API: how often each salient event occurs
under uniformly random actions. Usage, from the repository's top folder:

    PYTHONPATH=build/python /usr/bin/python3 examples/python/random_agent.py [imrl/playworld-v1] [steps]
"""

import collections
import sys

import imrl


def main():
    world = sys.argv[1] if len(sys.argv) > 1 else "imrl/playworld-v1"
    steps = int(sys.argv[2]) if len(sys.argv) > 2 else 100_000
    env = imrl.make(world)
    env.action_space.seed(0)
    obs, info = env.reset(seed=0)
    events = collections.Counter()
    episodes, total_reward = 1, 0.0
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        events.update(info["events"])
        total_reward += reward
        if terminated or truncated:
            obs, info = env.reset()
            episodes += 1
    names = env.events
    env.close()
    print(f"{world}: {steps} random steps, {episodes} episodes, extrinsic reward {total_reward:g}")
    for event in names:
        print(f"  {event:<16} {events[event]:>8}  ({events[event] / steps:.2%} of steps)")


if __name__ == "__main__":
    main()
