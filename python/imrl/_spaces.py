"""Gymnasium's Discrete, Box and MultiBinary spaces, for when gymnasium itself is not installed.

They follow gymnasium.spaces (1.0) in names, signatures, dtypes and sampling, so code written against
Gymnasium runs unchanged; where gymnasium is importable the worlds use its own spaces instead.
"""

import numpy as np


def _np_random(seed=None):
    """A generator seeded as gymnasium.utils.seeding.np_random seeds one: (generator, seed)."""
    if seed is not None and not (isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and seed >= 0):
        raise ValueError(f"Seed must be a non-negative integer or omitted, not {seed!r}")
    seed_seq = np.random.SeedSequence(None if seed is None else int(seed))
    return np.random.Generator(np.random.PCG64(seed_seq)), seed_seq.entropy


class Space:
    """What the spaces share: a shape, a dtype and a seedable random stream."""

    def __init__(self, shape, dtype, seed=None):
        self._shape = None if shape is None else tuple(shape)
        self.dtype = None if dtype is None else np.dtype(dtype)
        self._np_random = None
        if seed is not None:
            self.seed(seed)

    @property
    def shape(self):
        return self._shape

    @property
    def np_random(self):
        if self._np_random is None:
            self.seed()
        return self._np_random

    @property
    def is_np_flattenable(self):
        return True

    def seed(self, seed=None):
        """Seeds the space's random stream; returns [the seed used]."""
        self._np_random, used = _np_random(seed)
        return [used]

    def __contains__(self, x):
        return self.contains(x)


class Discrete(Space):
    """The integers start, ..., start + n - 1."""

    def __init__(self, n, seed=None, start=0):
        if not (isinstance(n, (int, np.integer)) and n > 0):
            raise ValueError(f"n (counts) have to be positive, not {n!r}")
        self.n = np.int64(n)
        self.start = np.int64(start)
        super().__init__((), np.int64, seed)

    def sample(self, mask=None):
        if mask is not None:
            mask = np.asarray(mask)
            if mask.dtype != np.int8 or mask.shape != (int(self.n),):
                raise ValueError(f"The mask must be an np.int8 array of shape ({self.n},), not {mask.dtype} {mask.shape}")
            valid = np.flatnonzero(mask == 1)
            if valid.size == 0:
                return self.start
            return self.start + self.np_random.choice(valid)
        return self.start + self.np_random.integers(self.n)

    def contains(self, x):
        if isinstance(x, int):
            value = np.int64(x)
        elif isinstance(x, (np.generic, np.ndarray)) and np.issubdtype(x.dtype, np.integer) and x.shape == ():
            value = np.int64(x)
        else:
            return False
        return bool(self.start <= value < self.start + self.n)

    def __repr__(self):
        return f"Discrete({self.n})" if self.start == 0 else f"Discrete({self.n}, start={self.start})"

    def __eq__(self, other):
        return isinstance(other, Discrete) and self.n == other.n and self.start == other.start


class Box(Space):
    """The arrays of `shape` between `low` and `high` (inclusive; infinite bounds allowed)."""

    def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
        dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low) if np.ndim(low) > 0 else np.shape(high)
        shape = tuple(int(d) for d in shape)
        self.low = np.full(shape, low, dtype=dtype) if np.ndim(low) == 0 else np.asarray(low, dtype=dtype)
        self.high = np.full(shape, high, dtype=dtype) if np.ndim(high) == 0 else np.asarray(high, dtype=dtype)
        if self.low.shape != shape or self.high.shape != shape:
            raise ValueError(f"low {self.low.shape} and high {self.high.shape} must both have the shape {shape}")
        if np.any(self.low > self.high):
            raise ValueError("Some low values are greater than their high values")
        self.bounded_below = -np.inf < self.low
        self.bounded_above = np.inf > self.high
        super().__init__(shape, dtype, seed)

    def is_bounded(self, manner="both"):
        below, above = bool(np.all(self.bounded_below)), bool(np.all(self.bounded_above))
        if manner == "both":
            return below and above
        if manner == "below":
            return below
        if manner == "above":
            return above
        raise ValueError(f"manner is not in {{'below', 'above', 'both'}}, actual value: {manner}")

    def sample(self, mask=None):
        if mask is not None:
            raise ValueError(f"Box.sample cannot be provided a mask, actual value: {mask}")
        high = self.high if self.dtype.kind == "f" else self.high.astype("int64") + 1
        sample = np.empty(self.shape)
        unbounded = ~self.bounded_below & ~self.bounded_above
        upp_bounded = ~self.bounded_below & self.bounded_above
        low_bounded = self.bounded_below & ~self.bounded_above
        bounded = self.bounded_below & self.bounded_above
        rng = self.np_random
        sample[unbounded] = rng.normal(size=unbounded[unbounded].shape)
        sample[low_bounded] = rng.exponential(size=low_bounded[low_bounded].shape) + self.low[low_bounded]
        sample[upp_bounded] = -rng.exponential(size=upp_bounded[upp_bounded].shape) + high[upp_bounded]
        sample[bounded] = rng.uniform(low=self.low[bounded], high=high[bounded], size=bounded[bounded].shape)
        if self.dtype.kind in "iu":
            sample = np.floor(sample)
        return sample.astype(self.dtype)

    def contains(self, x):
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (ValueError, TypeError):
                return False
        return bool(
            np.can_cast(x.dtype, self.dtype)
            and x.shape == self.shape
            and np.all(x >= self.low)
            and np.all(x <= self.high)
        )

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"

    def __eq__(self, other):
        return (
            isinstance(other, Box)
            and self.shape == other.shape
            and self.dtype == other.dtype
            and np.allclose(self.low, other.low)
            and np.allclose(self.high, other.high)
        )


class MultiBinary(Space):
    """The 0/1 arrays of shape (n,) (or of shape n, a sequence of sizes), of dtype int8."""

    def __init__(self, n, seed=None):
        if isinstance(n, int):
            self.n = n = int(n)
            shape = (n,)
        else:
            self.n = n = np.asarray(n)
            shape = tuple(int(d) for d in n)
        if not (np.asarray(shape) > 0).all():
            raise ValueError(f"n (counts) have to be positive, not {n!r}")
        super().__init__(shape, np.int8, seed)

    def sample(self, mask=None):
        """A uniform 0/1 array; with a mask (int8 of the space's shape), 0 and 1 are kept and 2 drawn."""
        if mask is not None:
            mask = np.asarray(mask)
            if mask.dtype != np.int8 or mask.shape != self.shape:
                raise ValueError(
                    f"The mask must be an np.int8 array of shape {self.shape}, not {mask.dtype} {mask.shape}"
                )
            if not np.all((mask == 0) | (mask == 1) | (mask == 2)):
                raise ValueError(f"All values of the mask should be 0, 1 or 2, actual values: {mask}")
            drawn = self.np_random.integers(low=0, high=2, size=self.n, dtype=self.dtype)
            return np.where(mask == 2, drawn, mask.astype(self.dtype))
        return self.np_random.integers(low=0, high=2, size=self.n, dtype=self.dtype)

    def contains(self, x):
        if isinstance(x, (list, tuple)):
            x = np.array(x)
        return bool(isinstance(x, np.ndarray) and self.shape == x.shape and np.all(np.logical_or(x == 0, x == 1)))

    def __repr__(self):
        return f"MultiBinary({self.n})"

    def __eq__(self, other):
        return isinstance(other, MultiBinary) and np.all(self.n == other.n)
