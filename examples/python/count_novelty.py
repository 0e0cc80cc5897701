"""Count-based novelty in Python: the same signal as imrl/count-novelty-v1 (see its README).

    r_int = beta / sqrt(N)

N counts arrivals in s_t+1 (over="state") or the pairs (s_t, a_t) (over="state-action"),
this visit included; with scope="events" only steps with a salient event are counted and
rewarded. Use it in a manifest as

    {"plugin": "imrl/python-v1",
     "params": {"module": "count_novelty.py", "class": "CountNovelty", "args": {"beta": 0.1}}}
"""

import math


class CountNovelty:
    def __init__(self, spec, seed, beta=0.1, over="state", scope="transitions"):
        if spec.state_count <= 0:
            raise ValueError(f"CountNovelty counts discrete states, but the world declares {spec.state_count}")
        if over not in ("state", "state-action"):
            raise ValueError(f'over must be "state" or "state-action", not {over!r}')
        if scope not in ("transitions", "events"):
            raise ValueError(f'scope must be "transitions" or "events", not {scope!r}')
        self.beta = float(beta)
        self.by_pair = over == "state-action"
        self.events_only = scope == "events"
        self.action_count = spec.action_count
        self.counts = {}

    def reward(self, t):
        if self.events_only and not t.events:
            return 0.0
        key = t.state * self.action_count + t.action if self.by_pair else t.next_state
        visits = self.counts.get(key, 0) + 1
        self.counts[key] = visits
        return self.beta / math.sqrt(visits)

    def reset(self):
        self.counts.clear()
