"""Box spaces: gymnasium.spaces.Box when gymnasium is importable, else a minimal stand-in with
the same attributes (shape, dtype, low, high, sample(), contains(), seed(), np_random), so the
environments work on Debian's python3 with numpy alone."""
import numpy as np

try:  # pragma: no cover - depends on the machine
    from gymnasium.spaces import Box as _GymBox
except ImportError:
    _GymBox = None


class _Box:
    """A box in R^n: low <= x <= high elementwise (the part of gymnasium.spaces.Box cfsim uses)."""

    def __init__(self, low, high, shape=None, dtype=np.float64, seed=None):
        self.dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low) if np.ndim(low) else np.shape(high)
        self.shape = tuple(int(n) for n in shape)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()
        self._np_random = None
        if seed is not None:
            self.seed(seed)

    @property
    def np_random(self):
        if self._np_random is None:
            self.seed()
        return self._np_random

    def seed(self, seed=None):
        self._np_random = np.random.default_rng(seed)
        return [seed]

    def sample(self, mask=None):
        """Uniform within bounded dimensions, normal where unbounded (as gymnasium)."""
        low, high = self.low.astype(np.float64), self.high.astype(np.float64)
        out = np.empty(self.shape)
        bounded = np.isfinite(low) & np.isfinite(high)
        out[bounded] = self.np_random.uniform(low[bounded], high[bounded])
        out[~bounded] = self.np_random.normal(size=int((~bounded).sum()))
        out = np.clip(out, low, high)
        return out.astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return bool(x.shape == self.shape and np.can_cast(x.dtype, self.dtype, "same_kind")
                    and np.all(x >= self.low) and np.all(x <= self.high))

    def __contains__(self, x):
        return self.contains(x)

    @property
    def is_bounded(self):
        return bool(np.all(np.isfinite(self.low)) and np.all(np.isfinite(self.high)))

    def __repr__(self):
        return "Box(%s, %s, %s, %s)" % (self.low.min(), self.high.max(), self.shape, self.dtype)


Box = _GymBox if _GymBox is not None else _Box
HAVE_GYMNASIUM = _GymBox is not None


def batch(space, n):
    """The space of n stacked samples of space (gymnasium.vector.utils.batch_space for a Box)."""
    return Box(np.broadcast_to(space.low, (n,) + space.shape),
               np.broadcast_to(space.high, (n,) + space.shape), dtype=space.dtype)
