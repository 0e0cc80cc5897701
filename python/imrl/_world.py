"""imrl.make: a world plugin as an environment with Gymnasium's API."""

import numbers

import numpy as np

from . import _imrl, _registry

try:
    import gymnasium as _gymnasium
except ImportError:
    _gymnasium = None

if _gymnasium is not None:
    from gymnasium.spaces import Box, Discrete, MultiBinary

    _bases = (_imrl.World, _gymnasium.Env)
else:
    from ._spaces import Box, Discrete, MultiBinary

    _bases = (_imrl.World,)


class World(*_bases):
    """A world plugin with Gymnasium's API (a gymnasium.Env where gymnasium is importable).

    Observations are the world's features, a new float64 array per step; the action space is
    Discrete(action_count). info["events"] lists the names of the step's salient events, and
    info["state"] is the world's state id, for worlds that have state ids.

    With a representation, the world's observations pass through that layer as in a training run
    (it learns from each one) and the observation is what it yields: its dense features (a Box), else
    its active sparse features as a 0/1 int8 vector (a MultiBinary), else its state id (an int, a
    Discrete); info["state"] is then the layer's state id and info["active"] its active indices.
    """

    metadata = {"render_modes": []}
    render_mode = None
    spec = None

    def __init__(self, id, representation=None, **params):
        layer, layer_params = _layer_request(representation)
        super().__init__(_registry.get(), id, params, layer, layer_params)
        self._made = True
        self._np_random = None
        self._np_random_seed = None
        self.action_space = Discrete(int(self.action_count))
        encoding = self.encoding
        if encoding is None or encoding["features"]:
            features = self.features if encoding is None else encoding["features"]
            self.observation_space = Box(
                low=np.array([low for _, low, _ in features], dtype=np.float64),
                high=np.array([high for _, _, high in features], dtype=np.float64),
                shape=(len(features),),
                dtype=np.float64,
            )
        elif encoding["sparse_features"] > 0:
            self.observation_space = MultiBinary(int(encoding["sparse_features"]))
        else:
            self.observation_space = Discrete(int(encoding["state_count"]))

    def reset(self, *, seed=None, options=None):
        """Starts an episode: (observation, info). A seed restarts the world's random stream (and
        np_random's); without one the stream goes on. The in-tree worlds take no options."""
        if seed is not None:
            if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
                raise ValueError(f"Seed must be a non-negative integer or omitted, not {seed!r}")
            seed = int(seed)
            if _gymnasium is not None:
                _gymnasium.Env.reset(self, seed=seed)
            else:
                from ._spaces import _np_random

                self._np_random, self._np_random_seed = _np_random(seed)
        if options is not None and not isinstance(options, dict):
            raise TypeError(f"options must be a dict or None, not {type(options).__name__}")
        return self._reset(seed)

    if _gymnasium is None:

        @property
        def np_random(self):
            """The environment's own generator (Gymnasium's Env.np_random), seeded by reset(seed=...)."""
            if self._np_random is None:
                from ._spaces import _np_random

                self._np_random, self._np_random_seed = _np_random()
            return self._np_random

        @np_random.setter
        def np_random(self, value):
            self._np_random = value

        @property
        def unwrapped(self):
            return self

        def render(self):
            return None

        def get_wrapper_attr(self, name):
            return getattr(self, name)

        def __enter__(self):
            return self

        def __exit__(self, *args):
            self.close()
            return False

    def close(self):
        """Releases the world; later calls raise RuntimeError."""
        self._close()

    def __str__(self):
        # A world whose plugin refused its parameters has no C++ object behind it, and a traceback
        # that shows its frame (pytest's does) still asks for its text.
        if not self.__dict__.get("_made", False):
            return "<World, not made>"
        if self.representation is None:
            return f"<World {self.id}>"
        return f"<World {self.id} representation={self.representation}>"

    __repr__ = __str__


def _layer_request(representation):
    """(plugin id, params) of make()'s `representation`: None, an id, or the manifest's form
    {"plugin": id, "params": {...}}."""
    if representation is None:
        return None, {}
    if isinstance(representation, str):
        return representation, {}
    if not isinstance(representation, dict):
        raise TypeError(
            'representation must be a plugin id, a dict {"plugin": id, "params": {...}} or None, '
            f"not {type(representation).__name__}"
        )
    unknown = sorted(set(representation) - {"plugin", "params"})
    if unknown:
        raise ValueError(f"representation has the keys 'plugin' and 'params' only, not {', '.join(map(repr, unknown))}")
    if not isinstance(representation.get("plugin"), str):
        raise ValueError(f"representation['plugin'] must be a plugin id, not {representation.get('plugin')!r}")
    params = representation.get("params", {})
    if not isinstance(params, dict):
        raise TypeError(f"representation['params'] must be a dict, not {type(params).__name__}")
    return representation["plugin"], params


def make(id, representation=None, **params):
    """A new world of plugin `id` with Gymnasium's API; `params` are the plugin's parameters
    (imrl.describe(id) lists them), the others take their defaults. `representation`, a plugin id or
    {"plugin": id, "params": {...}} as in a manifest, is the layer the observations pass through."""
    return World(id, representation, **params)
