"""The spaces of SearchEnv: gymnasium's when it is importable, else small stand-ins with the
same attributes (shape, dtype, low, high, n, spaces) and methods (contains, sample, seed)."""

from __future__ import annotations

import numpy as np

try:
    from gymnasium import spaces as _gym_spaces
except ImportError:  # gymnasium is optional
    _gym_spaces = None


class Box:
    """Arrays of a shape and dtype with elementwise bounds."""

    def __init__(self, low, high, shape, dtype):
        self.shape = tuple(shape)
        self.dtype = np.dtype(dtype)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape)
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape)
        self._rng = np.random.default_rng()

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)

    def contains(self, x) -> bool:
        x = np.asarray(x)
        return (x.shape == self.shape and x.dtype == self.dtype
                and bool(np.all(x >= self.low)) and bool(np.all(x <= self.high)))

    def sample(self):
        low = np.where(np.isfinite(self.low.astype(np.float64)), self.low, -1.0)
        high = np.where(np.isfinite(self.high.astype(np.float64)), self.high, 1.0)
        if self.dtype.kind in "ui":
            return self._rng.integers(low, high, endpoint=True, size=self.shape).astype(self.dtype)
        return self._rng.uniform(low, high, size=self.shape).astype(self.dtype)

    def __repr__(self):
        return f"Box({self.shape}, {self.dtype})"


class Discrete:
    """The integers 0 .. n-1."""

    def __init__(self, n: int):
        self.n = int(n)
        self.shape = ()
        self.dtype = np.dtype(np.int64)
        self._rng = np.random.default_rng()

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)

    def contains(self, x) -> bool:
        return isinstance(x, (int, np.integer)) and 0 <= int(x) < self.n

    def sample(self):
        return int(self._rng.integers(self.n))

    def __repr__(self):
        return f"Discrete({self.n})"


class Dict:
    """A dict of named spaces."""

    def __init__(self, spaces: dict):
        self.spaces = dict(spaces)

    def __getitem__(self, key):
        return self.spaces[key]

    def seed(self, seed=None):
        for i, s in enumerate(self.spaces.values()):
            s.seed(None if seed is None else seed + i)

    def contains(self, x) -> bool:
        return (isinstance(x, dict) and set(x) == set(self.spaces)
                and all(s.contains(x[k]) for k, s in self.spaces.items()))

    def sample(self):
        return {k: s.sample() for k, s in self.spaces.items()}

    def __repr__(self):
        return "Dict(" + ", ".join(f"{k}: {s!r}" for k, s in self.spaces.items()) + ")"


def box(low, high, shape, dtype):
    if _gym_spaces is not None:
        return _gym_spaces.Box(low=low, high=high, shape=shape, dtype=dtype)
    return Box(low, high, shape, dtype)


def discrete(n):
    return _gym_spaces.Discrete(n) if _gym_spaces is not None else Discrete(n)


def dict_space(spaces):
    return _gym_spaces.Dict(spaces) if _gym_spaces is not None else Dict(spaces)
