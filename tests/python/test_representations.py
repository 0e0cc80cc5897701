"""imrl.make(id, representation=...): every in-tree world through every in-tree layer, checked as
Gymnasium's environment checker checks an Env; encodings worked out by hand from the layers'
formulas; the layer's seed; the refusals. The fixture layers test/unit-scale-v1 (dense features
and state ids) and test/reads-sparse-v1 (reads what no world yields) are on IMRL_PLUGIN_PATH."""

import math

import numpy as np
import pytest

import imrl
from rollouts import rollout
from imrl import _spaces
from imrl._world import Box, Discrete, MultiBinary  # gymnasium's where it is importable, else _spaces'

PLUGINS = [p for p in imrl.plugins() if p["status"] == "ok"]
WORLDS = sorted(p["id"] for p in PLUGINS if p["kind"] == "environment" and p["id"].startswith("imrl/"))
LAYERS = sorted(p["id"] for p in PLUGINS if p["kind"] == "representation" and p["id"].startswith("imrl/"))
# A layer's defaults over every feature, except where they make too many cells: MiniGrid's 148
# features are gridded by the cell ahead and the heading.
LAYER_OVER = {("imrl/minigrid-v1", "imrl/grid-v1"): {
    "plugin": "imrl/grid-v1",
    "params": {"features": [{"name": "view_3_5_object", "bins": 11}, {"name": "direction", "bins": 4}]}}}
PAIRS = [(world, layer) for world in WORLDS for layer in LAYERS]


def layer_for(world, layer):
    return LAYER_OVER.get((world, layer), layer)

# A grid over continuous playworld: manifests/continuous-playworld.json's 1,800 cells.
CELLS = [("x", 10), ("y", 5), ("heading_cos", 3), ("heading_sin", 3), ("light", 2), ("door", 2)]
GRID = {"plugin": "imrl/grid-v1", "params": {"features": [{"name": n, "bins": b} for n, b in CELLS]}}


def test_the_in_tree_layers_and_fixtures_are_found():
    assert set(LAYERS) == {"imrl/grid-v1", "imrl/tile-coding-v1", "imrl/growing-map-v1"}
    assert {"test/unit-scale-v1", "test/reads-sparse-v1"} <= {p["id"] for p in PLUGINS}
    assert len(PAIRS) == len(WORLDS) * 3 and "imrl/continuous-playworld-v1" in WORLDS


def same(a, b):
    """Observations or infos equal, numpy arrays compared by dtype and value."""
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.dtype == b.dtype and np.array_equal(a, b)
    return type(a) is type(b) and a == b


def check_observation(env, obs, info):
    """What Gymnasium's checker asks of an observation, and what info holds with each kind of layer."""
    space = env.observation_space
    assert space.contains(obs), obs
    encoding = env.encoding
    if encoding["features"]:
        assert isinstance(obs, np.ndarray) and obs.dtype == np.float64 and obs.shape == space.shape
    elif encoding["sparse_features"] > 0:
        assert isinstance(obs, np.ndarray) and obs.dtype == np.int8 and obs.shape == (encoding["sparse_features"],)
    else:
        assert isinstance(obs, int) and 0 <= obs < encoding["state_count"]
    assert isinstance(info["events"], list) and all(e in env.events for e in info["events"])
    if encoding["state_count"] > 0:
        assert isinstance(info["state"], int) and 0 <= info["state"] < encoding["state_count"]
        if not encoding["features"]:
            assert obs == info["state"]
    else:
        assert "state" not in info
    if encoding["sparse_features"] > 0:
        active = info["active"]
        assert isinstance(active, np.ndarray) and active.dtype == np.int64
        if not encoding["features"]:
            assert np.array_equal(np.flatnonzero(obs), active)
    else:
        assert "active" not in info


@pytest.mark.parametrize("world, layer", PAIRS)
def test_spaces_follow_what_the_layer_yields(world, layer):
    env = imrl.make(world, representation=layer_for(world, layer))
    assert env.representation == layer
    encoding = env.encoding
    space = env.observation_space
    if layer == "imrl/tile-coding-v1":
        assert isinstance(space, MultiBinary) and space.n == encoding["sparse_features"] == 4096
        assert space.shape == (4096,) and space.dtype == np.int8
    else:
        assert isinstance(space, Discrete) and space.n == encoding["state_count"] > 0
        assert space.shape == () and space.dtype == np.int64
    assert env.action_space.n == env.action_count and env.features == imrl.make(world).features
    space.seed(3)
    assert all(space.contains(space.sample()) for _ in range(20))
    assert isinstance(env.representation_report(), dict)


@pytest.mark.parametrize("world, layer", PAIRS)
def test_step_types_and_bounds(world, layer):
    env = imrl.make(world, representation=layer_for(world, layer))
    obs, info = env.reset(seed=1)
    check_observation(env, obs, info)
    for _ in range(300):
        result = env.step(env.action_space.sample())
        assert isinstance(result, tuple) and len(result) == 5
        obs, reward, terminated, truncated, info = result
        check_observation(env, obs, info)
        assert isinstance(reward, float) and np.isfinite(reward)
        assert isinstance(terminated, bool) and isinstance(truncated, bool)
        if terminated or truncated:
            check_observation(env, *env.reset())
    env.close()
    with pytest.raises(RuntimeError, match="closed"):
        env.representation_report()


@pytest.mark.parametrize("world, layer", PAIRS)
def test_seeded_resets_reproduce(world, layer):
    first_env = imrl.make(world, representation=layer_for(world, layer))
    again_env = imrl.make(world, representation=layer_for(world, layer))
    first, again = rollout(first_env, 7, 300), rollout(again_env, 7, 300)
    assert len(first) == len(again)
    for (obs_a, reward_a, info_a), (obs_b, reward_b, info_b) in zip(first, again):
        assert same(obs_a, obs_b) and reward_a == reward_b and same(info_a, info_b)
    assert first_env.representation_report() == again_env.representation_report()
    # One object, reset with the same seed, starts over, the layer with it: what it learned in
    # between (a growing map's nodes) is forgotten.
    replay = rollout(first_env, 7, 300)
    assert all(same(a[0], b[0]) and same(a[2], b[2]) for a, b in zip(first, replay))
    assert first_env.representation_report() == again_env.representation_report()


def grid_state(features, names):
    """imrl/grid-v1's formula (its README) for CELLS over continuous playworld's features."""
    bounds = {n: (lo, hi) for n, lo, hi in names}
    state = 0
    for (name, bins), value in zip(CELLS, (features[[n for n, _, _ in names].index(c)] for c, _ in CELLS)):
        low, high = bounds[name]
        t = (value - low) * (bins / (high - low))
        state = state * bins + (bins - 1 if t >= bins else math.floor(t) if t > 0 else 0)
    return state


def test_a_grid_over_continuous_playworld_gives_the_cells_of_its_formula():
    env = imrl.make("imrl/continuous-playworld-v1", representation=GRID)
    assert env.observation_space == Discrete(1800)
    obs, info = env.reset(seed=1)
    # The world's reset(seed=1): x = 3.749 (bin 3 of 10 over [0, 10]), y = 0.238 (bin 0 of 5),
    # heading cos -0.585 and sin -0.811 (bin 0 of 3 over [-1, 1]), light and door 0: with strides
    # 180, 36, 12, 4, 2, 1, state 3 * 180 = 540.
    assert obs == 540 and info == {"events": [], "state": 540}
    # Along a rollout, the layer's state is the formula's over the world's own observation.
    world = imrl.make("imrl/continuous-playworld-v1")
    cells, plain = rollout(env, 5, 400), rollout(world, 5, 400)
    assert len(cells) == len(plain)
    assert [obs for obs, _, _ in cells] == [grid_state(obs, world.features) for obs, _, _ in plain]
    assert len({obs for obs, _, _ in cells}) > 5
    assert [info["events"] for _, _, info in cells] == [info["events"] for _, _, info in plain]


TILES = {"plugin": "imrl/tile-coding-v1", "params": {"features": ["x", "y"], "tilings": 4, "tiles": 4, "size": 100}}


def tiles_of(x, y):
    """imrl/tile-coding-v1's formula (its README) for TILES: x in [0, 10], y in [0, 5], T = 4 tiles,
    n = 4 tilings, m = 25 indices per tiling, which (T + 1)^2 = 25 tiles fit without hashing."""
    s = [min(max(x * 4 / 10, 0), 4), min(max(y * 4 / 5, 0), 4)]
    active = []
    for i in range(4):
        c = [math.floor(s[j] + ((i * (2 * j + 1)) % 4) / 4) for j in range(2)]
        active.append(i * 25 + c[0] + c[1] * 5)
    return active


def test_tile_coding_over_continuous_playworld_gives_the_tiles_of_its_formula():
    env = imrl.make("imrl/continuous-playworld-v1", representation=TILES)
    assert env.observation_space == MultiBinary(100)
    obs, info = env.reset(seed=1)
    # x = 3.749, y = 0.238: s = (1.4998, 0.1903); tiling i shifts x by i/4 and y by (3i mod 4)/4
    # tiles: tiles (1, 0), (1, 0), (1, 0), (2, 0), numbered x + 5 y in blocks of 25.
    assert info["active"].tolist() == [1, 26, 51, 77]
    assert obs.dtype == np.int8 and np.flatnonzero(obs).tolist() == [1, 26, 51, 77] and obs.sum() == 4
    assert env.representation_report() == {"features": ["x", "y"], "hashed": False}
    world = imrl.make("imrl/continuous-playworld-v1")
    for (_, _, info), (obs, _, _) in zip(rollout(env, 5, 400), rollout(world, 5, 400)):
        assert info["active"].tolist() == tiles_of(obs[0], obs[1])


def test_a_growing_map_learns_from_every_training_observation():
    # Threshold 0 and a still map: each new observation becomes a node, in the order first seen.
    layer = {"plugin": "imrl/growing-map-v1", "params": {"threshold": 0.0, "max_nodes": 100000}}
    env = imrl.make("imrl/playworld-v1", representation=layer)
    assert env.representation_report()["nodes"] == 0
    assert env.reset(seed=3) == (0, {"events": [], "state": 0})
    assert env.representation_report()["nodes"] == 1
    mapped = rollout(env, 3, 500)
    plain = rollout(imrl.make("imrl/playworld-v1"), 3, 500)
    first_seen = {}
    expected = [first_seen.setdefault(tuple(obs), len(first_seen)) for obs, _, _ in plain]
    assert [obs for obs, _, _ in mapped] == expected
    assert env.representation_report()["nodes"] == len(first_seen) > 10
    # An unseeded reset goes on with the map (its observation a node of it, or a new one); a seeded
    # one starts a new map.
    state, _ = env.reset()
    nodes = env.representation_report()["nodes"]
    assert state < nodes and nodes in (len(first_seen), len(first_seen) + 1)
    assert nodes == len(first_seen) or state == len(first_seen)
    env.reset(seed=3)
    assert env.representation_report()["nodes"] == 1


def derive_seed(parent, tag):
    """imrl::derive_seed (framework/include/imrl/random.hpp): FNV-1a of the tag, mixed by splitmix64."""

    def mix(x):
        x = (x + 0x9E3779B97F4A7C15) & 0xFFFFFFFFFFFFFFFF
        x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & 0xFFFFFFFFFFFFFFFF
        x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & 0xFFFFFFFFFFFFFFFF
        return x ^ (x >> 31)

    h = 0xCBF29CE484222325
    for c in tag.encode():
        h = ((h ^ c) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return mix(parent ^ mix(h))


def test_the_layer_is_seeded_from_resets_seed_as_a_run_seeds_it():
    env = imrl.make("imrl/playworld-v1", representation="test/unit-scale-v1")
    assert env.representation_report() == {"seed": derive_seed(0, "representation"), "encoded": 0}
    env.reset(seed=5)
    assert env.representation_report() == {"seed": derive_seed(5, "representation"), "encoded": 1}
    assert derive_seed(5, "representation") == 140866276557141456
    env.step(0)
    env.reset()
    assert env.representation_report() == {"seed": derive_seed(5, "representation"), "encoded": 3}
    env.reset(seed=2**64 - 1)
    assert env.representation_report() == {"seed": derive_seed(2**64 - 1, "representation"), "encoded": 1}


def test_dense_features_make_a_box_and_the_layers_state_is_in_info():
    env = imrl.make("imrl/playworld-v1", representation={"plugin": "test/unit-scale-v1", "params": {"period": 3}})
    world = imrl.make("imrl/playworld-v1")
    space = env.observation_space
    assert isinstance(space, Box) and space.dtype == np.float64 and space.shape == (len(world.features),)
    assert np.array_equal(space.low, np.zeros(space.shape)) and np.array_equal(space.high, np.ones(space.shape))
    assert env.encoding == {
        "state_count": 3,
        "features": [(name, 0.0, 1.0) for name, _, _ in world.features],
        "sparse_features": 0,
    }
    low = np.array([lo for _, lo, _ in world.features])
    high = np.array([hi for _, _, hi in world.features])
    for k, ((obs, _, info), (plain, _, plain_info)) in enumerate(zip(rollout(env, 4, 200), rollout(world, 4, 200))):
        check_observation(env, obs, info)
        assert np.array_equal(obs, (plain - low) / (high - low))
        # The world's state would be plain_info["state"]; the layer's is its count of encodes.
        assert info["state"] == (k + 1) % 3 and "active" not in info
        assert info["events"] == plain_info["events"]


def test_without_a_representation_nothing_changes():
    env = imrl.make("imrl/playworld-v1")
    assert env.representation is None and env.encoding is None and env.representation_report() is None
    assert str(env) == "<World imrl/playworld-v1>"
    assert str(imrl.make("imrl/playworld-v1", representation="imrl/grid-v1")) == (
        "<World imrl/playworld-v1 representation=imrl/grid-v1>"
    )


def test_a_representation_and_world_parameters_go_together():
    env = imrl.make("imrl/gridworld-v1", size=8, representation={"plugin": "imrl/grid-v1", "params": {"bins": 4}})
    assert env.state_count == 64 and env.observation_space == Discrete(16)


def test_unknown_representations_and_parameters_are_refused_with_a_suggestion():
    unknown = r"\[imrl.registry.unknown_id\] no plugin with id 'imrl/grdi-v1'.*did you mean 'imrl/grid-v1'"
    with pytest.raises(imrl.Error, match=unknown):
        imrl.make("imrl/playworld-v1", representation="imrl/grdi-v1")
    with pytest.raises(imrl.Error, match=r"\[imrl.python.unknown_param\] imrl/grid-v1 has no parameter 'bin'; did you mean"):
        imrl.make("imrl/playworld-v1", representation={"plugin": "imrl/grid-v1", "params": {"bin": 3}})
    with pytest.raises(imrl.Error, match=r"\[imrl.python.unknown_param\] test/reads-sparse-v1 has no parameter 'x'; it takes"):
        imrl.make("imrl/playworld-v1", representation={"plugin": "test/reads-sparse-v1", "params": {"x": 1}})
    with pytest.raises(imrl.Error, match=r"\[imrl.plugin.exception\] plugin imrl/grid-v1 threw from create.*'bins' is 0"):
        imrl.make("imrl/playworld-v1", representation={"plugin": "imrl/grid-v1", "params": {"bins": 0}})


def test_a_plugin_that_is_no_representation_is_refused():
    wrong = r"\[imrl.loader.wrong_kind\] plugin imrl/q-learning-v1 is a learner plugin, not a representation plugin"
    with pytest.raises(imrl.Error, match=wrong):
        imrl.make("imrl/playworld-v1", representation="imrl/q-learning-v1")
    with pytest.raises(imrl.Error, match=r"\[imrl.loader.wrong_kind\] plugin imrl/gridworld-v1 is an environment"):
        imrl.make("imrl/playworld-v1", representation="imrl/gridworld-v1")


def test_a_layer_that_reads_what_the_world_does_not_yield_is_refused_as_a_manifest_is():
    message = (
        "[imrl.manifest.reads] representation test/reads-sparse-v1 reads sparse features, which environment "
        "imrl/playworld-v1 does not yield: choose an environment that yields them, or a representation that "
        "reads state ids or dense features"
    )
    with pytest.raises(imrl.Error) as refused:
        imrl.make("imrl/playworld-v1", representation="test/reads-sparse-v1")
    assert str(refused.value) == message


def test_a_malformed_representation_argument_is_refused():
    with pytest.raises(TypeError, match="representation must be a plugin id"):
        imrl.make("imrl/playworld-v1", representation=3)
    with pytest.raises(ValueError, match="'parms'"):
        imrl.make("imrl/playworld-v1", representation={"plugin": "imrl/grid-v1", "parms": {}})
    with pytest.raises(ValueError, match=r"representation\['plugin'\] must be a plugin id"):
        imrl.make("imrl/playworld-v1", representation={"params": {}})
    with pytest.raises(TypeError, match=r"representation\['params'\] must be a dict"):
        imrl.make("imrl/playworld-v1", representation={"plugin": "imrl/grid-v1", "params": [1]})


def test_the_fallback_multibinary_follows_gymnasium():
    space = _spaces.MultiBinary(6)
    assert space.n == 6 and space.shape == (6,) and space.dtype == np.int8 and repr(space) == "MultiBinary(6)"
    assert space.seed(9) == [9]
    samples = [space.sample() for _ in range(50)]
    assert all(s.dtype == np.int8 and s.shape == (6,) and space.contains(s) for s in samples)
    assert {int(v) for s in samples for v in s} == {0, 1}
    space.seed(9)
    assert all(np.array_equal(s, space.sample()) for s in samples)
    assert space.contains([0, 1, 1, 0, 0, 1]) and (np.zeros(6, dtype=np.int8) in space)
    assert not space.contains(np.array([0, 1, 2, 0, 0, 1])) and not space.contains(np.zeros(5, dtype=np.int8))
    assert not space.contains(3)
    mask = np.array([0, 1, 2, 2, 0, 1], dtype=np.int8)
    masked = [space.sample(mask) for _ in range(50)]
    assert all(m[0] == 0 and m[1] == 1 and m[4] == 0 and m[5] == 1 for m in masked)
    assert {int(m[2]) for m in masked} == {0, 1}
    with pytest.raises(ValueError):
        space.sample(np.zeros(6, dtype=np.int64))
    with pytest.raises(ValueError):
        space.sample(np.full(6, 3, dtype=np.int8))
    grid = _spaces.MultiBinary([2, 3])
    assert grid.shape == (2, 3) and grid.sample().shape == (2, 3)
    assert space == _spaces.MultiBinary(6) and space != _spaces.MultiBinary(5)
    with pytest.raises(ValueError):
        _spaces.MultiBinary(0)
