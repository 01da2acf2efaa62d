"""One environment (gymnasium.Env): a task on one vehicle, stepped in distributed lockstep (the
run's processes over DDS, as it would fly with real hardware in the loop) or fused (the vector
environment's C core, one environment). Both give the same episode bit for bit."""
import numpy as np

from . import client as _client
from . import tasks, vector

try:  # pragma: no cover - depends on the machine
    import gymnasium as _gym
    _EnvBase = _gym.Env
except ImportError:
    _EnvBase = object

BACKENDS = ("lockstep", "fused")


class CfsimEnv(_EnvBase):
    """reset(seed=None, options=None) -> (obs, info); step(action) -> (obs, reward, terminated,
    truncated, info); observation_space, action_space, render() (RGB array), close()."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, task="hover", action_level="attitude", backend="lockstep",
                 scenario=vector.DEFAULT_SCENARIO, sets=(), rate_hz=vector.DEFAULT_RATE_HZ,
                 max_steps=None, render_mode=None, bin_dir=None, **task_options):
        if backend not in BACKENDS:
            raise ValueError("unknown backend '%s'; backends: %s" % (backend, ", ".join(BACKENDS)))
        if render_mode not in (None, "rgb_array"):
            raise ValueError("render_mode '%s': only 'rgb_array'" % render_mode)
        self.task = tasks.make_task(task, **task_options)
        sets = tasks.level_sets(action_level, sets)
        if backend == "fused":
            core = vector._VecCore(1, scenario, sets, int(rate_hz), 0)
        else:
            core = vector._LockstepCore(scenario, sets, int(rate_hz), bin_dir)
        self._b = vector._Batch(core, self.task, action_level, max_steps)
        self.backend = backend
        self.dt = core.dt
        self.action_space = self._b.single_action_space
        self.observation_space = self._b.single_observation_space
        self.render_mode = render_mode
        self._over = True
        self._closed = False

    def reset(self, *, seed=None, options=None):
        """Seeds the environment's generator when seed is given; every reset draws the
        episode's run.seed and start from it."""
        if _EnvBase is not object:  # gymnasium.Env: seeds its np_random, as its API asks
            super().reset(seed=seed)
        obs, seeds = self._b.reset(seed)
        self._over = False
        return obs[0], {"episode_seed": seeds[0], "time": 0.0}

    def step(self, action):
        if self._over:
            raise _client.CfsimError("step after the episode ended (or before reset): call reset")
        obs, reward, terminated, truncated = self._b.step(np.asarray(action).reshape(1, -1))
        self._over = bool(terminated[0] or truncated[0])
        return (obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]),
                {"time": float(self._b.steps[0] * self.dt), "reference": self.task.reference(
                    self._b.steps[0]).copy()})

    def render(self, width=320, height=240):
        return self._b.render(0, width, height)

    def close(self):
        """Ends the run and stops its processes; nothing of the run stays on disk."""
        if not self._closed:
            self._closed = True
            self._b.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __del__(self):
        try:
            self.close()
        except Exception:  # noqa: BLE001 - interpreter shutdown
            pass
