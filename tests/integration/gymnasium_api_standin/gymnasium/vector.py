"""NOT gymnasium.vector: a stand-in (see ../README.md)."""
from enum import Enum


class AutoresetMode(Enum):
    NEXT_STEP = "NextStep"
    SAME_STEP = "SameStep"
    DISABLED = "Disabled"


class VectorEnv:
    """The part of gymnasium.vector.VectorEnv cfsim relies on: reset takes one int seed."""

    closed = False
    reset_seeds = None

    def reset(self, *, seed=None, options=None):
        if seed is not None and not isinstance(seed, int):
            raise TypeError("VectorEnv.reset: seed must be an int or None, got %r" % (seed,))
        if self.reset_seeds is None:
            self.reset_seeds = []
        self.reset_seeds.append(seed)
