"""Every in-tree world through imrl.make, checked as Gymnasium's environment checker checks an Env."""

import numpy as np
import pytest

import imrl
from rollouts import rollout

WORLDS = sorted(p["id"] for p in imrl.plugins() if p["status"] == "ok" and p["kind"] == "environment")


def test_the_in_tree_worlds_are_found():
    assert {"imrl/gridworld-v1", "imrl/playworld-v1", "imrl/playroom-v1", "imrl/distractor-v1"} <= set(WORLDS)


@pytest.mark.parametrize("world", WORLDS)
def test_spaces(world):
    env = imrl.make(world)
    assert env.action_space.n == env.action_count > 0
    assert env.action_space.dtype == np.int64 and env.action_space.shape == ()
    space = env.observation_space
    assert space.dtype == np.float64 and space.shape == (len(env.features),)
    assert np.array_equal(space.low, [low for _, low, _ in env.features])
    assert np.array_equal(space.high, [high for _, _, high in env.features])
    env.action_space.seed(3)
    samples = [env.action_space.sample() for _ in range(200)]
    assert all(env.action_space.contains(a) for a in samples)
    assert set(int(a) for a in samples) == set(range(env.action_count))
    assert not env.action_space.contains(env.action_count) and not env.action_space.contains(-1)
    assert not env.action_space.contains(0.5)
    space.seed(3)
    assert all(space.contains(space.sample()) for _ in range(20)) or not space.is_bounded()
    assert isinstance(env.metadata, dict) and "render_modes" in env.metadata
    env.close()


@pytest.mark.parametrize("world", WORLDS)
def test_step_types_and_bounds(world):
    env = imrl.make(world)
    obs, info = env.reset(seed=1)
    assert isinstance(obs, np.ndarray) and obs.dtype == np.float64 and env.observation_space.contains(obs)
    assert isinstance(info, dict)
    for _ in range(500):
        result = env.step(env.action_space.sample())
        assert isinstance(result, tuple) and len(result) == 5
        obs, reward, terminated, truncated, info = result
        assert env.observation_space.contains(obs), obs
        assert isinstance(reward, float) and np.isfinite(reward)
        assert isinstance(terminated, bool) and isinstance(truncated, bool)
        assert isinstance(info, dict)
        assert isinstance(info["events"], list) and all(e in env.events for e in info["events"])
        if env.state_count > 0:
            assert isinstance(info["state"], int) and 0 <= info["state"] < env.state_count
        else:
            assert "state" not in info
        if terminated or truncated:
            obs, info = env.reset()
            assert env.observation_space.contains(obs)


@pytest.mark.parametrize("world", WORLDS)
def test_seeded_resets_reproduce(world):
    first = rollout(imrl.make(world), 7, 400)
    again = rollout(imrl.make(world), 7, 400)
    assert len(first) == len(again)
    for (obs_a, reward_a, info_a), (obs_b, reward_b, info_b) in zip(first, again):
        assert np.array_equal(obs_a, obs_b) and reward_a == reward_b and info_a == info_b
    # One object, reset with the same seed, starts over.
    env = imrl.make(world)
    obs, info = env.reset(seed=11)
    for _ in range(50):
        env.step(0)
    assert np.array_equal(env.reset(seed=11)[0], obs)


@pytest.mark.parametrize("world", WORLDS)
def test_observations_are_copies(world):
    env = imrl.make(world)
    obs, _ = env.reset(seed=2)
    kept = obs.copy()
    env.step(0)
    assert np.array_equal(obs, kept)


@pytest.mark.parametrize("world", WORLDS)
def test_stepping_outside_an_episode_raises(world):
    env = imrl.make(world)
    with pytest.raises(RuntimeError, match="before reset"):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.step(env.action_count)
    with pytest.raises(TypeError):
        env.step(0.5)
    for _ in range(100000):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            break
    else:
        pytest.skip(f"{world} did not end an episode in 100000 steps")
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(0)
    env.reset()
    env.step(0)
    env.close()
    with pytest.raises(RuntimeError, match="closed"):
        env.reset()


def test_reset_refuses_a_bad_seed():
    env = imrl.make("imrl/gridworld-v1")
    for seed in (-1, 1.5, "1", True):
        with pytest.raises(ValueError):
            env.reset(seed=seed)


def test_parameters_reach_the_world():
    assert imrl.make("imrl/gridworld-v1", size=7).state_count == 49
    size = next(p for p in imrl.describe("imrl/gridworld-v1")["params"] if p["name"] == "size")
    assert imrl.make("imrl/gridworld-v1").state_count == size["default"] ** 2


def test_unknown_ids_and_parameters_are_refused_with_a_suggestion():
    with pytest.raises(imrl.Error, match=r"\[imrl.registry.unknown_id\].*gridworld-v1"):
        imrl.make("imrl/gridwrld-v1")
    with pytest.raises(imrl.Error, match=r"\[imrl.python.unknown_param\].*did you mean 'size'"):
        imrl.make("imrl/gridworld-v1", sise=5)
    with pytest.raises(imrl.Error, match=r"\[imrl.loader.wrong_kind\]"):
        imrl.make("imrl/count-novelty-v1")


def test_plugins_and_describe_match_the_command_line():
    listed = {p["id"]: p for p in imrl.plugins()}
    assert listed["imrl/playworld-v1"]["kind"] == "environment"
    assert "imrl.predictor" in listed["imrl/options-v1"]["provides"]
    d = imrl.describe("imrl/count-novelty-v1")
    assert d["kind"] == "motivation" and d["id"] == "imrl/count-novelty-v1"
    beta = next(p for p in d["params"] if p["name"] == "beta")
    assert beta["type"] == "real" and beta["default"] == 0.1 and beta["min"] == 0.0 and beta["max"] == float("inf")
    over = next(p for p in d["params"] if p["name"] == "over")
    assert over["choices"] == ["state", "state-action"]
    assert "beta" in d["text"] and "imrl/count-novelty-v1" in d["text"]
