"""imrl/minigrid-v1 through imrl.make: Farama's recorded observations come back from Python, fixed
layouts give state ids, and, where Gymnasium is importable, its own checker passes."""

import gzip
import json

import numpy as np
import pytest

import imrl
from conftest import SOURCE_DIR

TRACES = SOURCE_DIR / "plugins" / "environments" / "minigrid" / "tests" / "traces"


def episodes(name):
    with gzip.open(TRACES / f"{name}.jsonl.gz", "rt") as lines:
        return [json.loads(line) for line in lines]


def expected(record):
    return np.array(record["image"] + [record["direction"]], dtype=np.float64)


def test_the_observation_is_the_view_then_the_direction():
    env = imrl.make("imrl/minigrid-v1", env="DoorKey-8x8")
    assert env.observation_space.shape == (148,)
    assert env.observation_space.high[0] == 10 and env.observation_space.high[147] == 3
    assert env.action_space.n == 7
    assert env.state_count == 0


@pytest.mark.parametrize("name", ["planned-KeyCorridorS3R3", "MultiRoom-N4-S5"])
def test_a_recorded_episode_replays_from_its_layout(name):
    for episode in episodes(name)[:3]:
        family = episode["env"].removeprefix("MiniGrid-").rsplit("-v", 1)[0]
        env = imrl.make("imrl/minigrid-v1", env=family, layout=episode["layout"], max_states=10_000_000)
        assert env.state_count > 0
        obs, info = env.reset(seed=episode["seed"])
        assert np.array_equal(obs, expected(episode["first"]))
        for step in episode["steps"]:
            obs, reward, terminated, truncated, info = env.step(step["action"])
            assert np.array_equal(obs, expected(step))
            assert reward == step["reward"]
            assert (terminated, truncated) == (step["terminated"], step["truncated"])
            assert 0 <= info["state"] < env.state_count


def test_a_bad_layout_is_refused_with_where_it_is_wrong():
    layout = episodes("DoorKey-5x5")[0]["layout"]
    layout["agent"] = [0, 0, 0]
    with pytest.raises(imrl.Error, match="layout/agent"):
        imrl.make("imrl/minigrid-v1", env="DoorKey-5x5", layout=layout)


def test_gymnasiums_own_checker_passes():
    checker = pytest.importorskip("gymnasium.utils.env_checker")
    checker.check_env(imrl.make("imrl/minigrid-v1", env="DoorKey-8x8"), skip_render_check=True)
