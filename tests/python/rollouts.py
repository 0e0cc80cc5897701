"""What the world tests share: a seeded random rollout."""


def rollout(env, seed, steps):
    """(observation, reward, info) of `steps` steps from reset(seed=seed), actions from a seeded
    action space, resetting (unseeded) at every episode's end."""
    env.action_space.seed(seed)
    obs, info = env.reset(seed=seed)
    trace = [(obs, 0.0, info)]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        trace.append((obs, reward, info))
        if terminated or truncated:
            obs, info = env.reset()
            trace.append((obs, 0.0, info))
    return trace
