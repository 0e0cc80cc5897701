"""Signals that break the contract, for the tests: one raises at a given step, one returns NaN, one calls
os._exit."""

import os


class RaisesAt:
    def __init__(self, spec, seed, step):
        self.step = step

    def reward(self, t):
        if t.step == self.step:
            raise ValueError(f"deliberate failure at step {t.step}")
        return 0.0

    def reset(self):
        pass


class NaNAt:
    def __init__(self, spec, seed, step):
        self.step = step

    def reward(self, t):
        return float("nan") if t.step == self.step else 0.0

    def reset(self):
        pass


class Probe:
    """Records what a transition shows, and returns it through the reward, for the tests."""

    def __init__(self, spec, seed, **args):
        self.spec = spec
        self.seed = seed
        self.args = args
    def reward(self, t):
        assert t.obs.flags.writeable is False and t.next_obs.dtype == "float64"
        assert len(t.obs) == len(self.spec.features)
        assert isinstance(t.events, tuple) and all(e in self.spec.events for e in t.events)
        assert 0 <= t.next_state < self.spec.state_count and 0 <= t.action < self.spec.action_count
        return float(t.next_state) * self.args.get("scale", 1.0)

    def reset(self):
        pass


class ExitsAt:
    """Ends the process at a given step, as a careless signal might; a child it forks first ends
    the same way, as multiprocessing's children do."""

    def __init__(self, spec, seed, step):
        self.step = step

    def reward(self, t):
        if t.step == self.step:
            child = os.fork()
            if child == 0:
                os._exit(7)
            _, status = os.waitpid(child, 0)
            assert os.waitstatus_to_exitcode(status) == 7, status
            os._exit(0)
        return 0.0

    def reset(self):
        pass
