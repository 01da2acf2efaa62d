"""NOT gymnasium.spaces: a stand-in Box that checks its arguments and records them."""
import numpy as np

made = []  # (low, high, shape, dtype) of every Box built


class Box:
    def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
        if shape is None:
            if np.ndim(low) == 0 and np.ndim(high) == 0:
                raise ValueError("Box: scalar low and high need a shape")
            shape = np.shape(low) if np.ndim(low) else np.shape(high)
        self.shape = tuple(shape)
        self.dtype = np.dtype(dtype)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()
        if np.any(self.low > self.high):
            raise ValueError("Box: low > high")
        made.append((self.low, self.high, self.shape, self.dtype))

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))
