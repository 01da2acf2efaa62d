"""The environments: cores that step the simulation, and the Gymnasium-shaped envs on them.

A core steps n environments and knows nothing of tasks:
  _VecCore       the vector environment of libcfsim-client (cfsim_vec.h): every service in this
                 process, no DDS, one C call steps all n with one batch of actions;
  _LockstepCore  one distributed lockstep run (cfsim_client.h), n = 1.
Both fly the same episode bit for bit for the same seed, settings and actions.
"""
import ctypes
import os
import shutil
import tempfile

import numpy as np

from . import client as _client
from . import spaces, tasks

try:  # pragma: no cover - depends on the machine
    import gymnasium as _gym
    _VectorBase = _gym.vector.VectorEnv
    # gymnasium >= 1.1 names the mode with an enum, and its wrappers refuse anything else
    _NEXT_STEP = getattr(getattr(_gym.vector, "AutoresetMode", None), "NEXT_STEP", "NextStep")
except ImportError:
    _gym = None
    _VectorBase = object
    _NEXT_STEP = "NextStep"

DEFAULT_RATE_HZ = 100
DEFAULT_SCENARIO = "policy/hover"
_SEED_LIMIT = 2 ** 63 - 1


def _ptr(a):
    return a.ctypes.data_as(ctypes.c_void_p)


class _VecCore:
    def __init__(self, n, scenario, sets, rate_hz, threads):
        lib = _client.load()
        self._lib = lib
        self._handle = None
        self._sets, n_sets = _client._texts(sets)
        cfg = _client._VecConfig(scenario.encode(), self._sets, n_sets, n, rate_hz, threads, None)
        err = ctypes.create_string_buffer(1024)
        h = lib.cfsim_vec_open(ctypes.byref(cfg), err, len(err))
        if not h:
            raise _client.CfsimError(err.value.decode(errors="replace"))
        self._handle = h
        self.n = n
        self.dt = lib.cfsim_vec_dt(h)
        self.episode_steps = int(lib.cfsim_vec_episode_steps(h))
        self.raw = np.zeros((n, tasks.OBS_SIZE))
        self._actions = np.zeros((n, _client.ACTION_DOUBLES))
        self._done = np.zeros(n, dtype=np.int32)

    def _error(self):
        return _client.CfsimError(self._lib.cfsim_vec_error(self._handle).decode(errors="replace"))

    def reset(self, i, seed, settings):
        arr, k = _client._texts(settings)
        opts = _client._ResetOptions(seed, arr, k)
        if self._lib.cfsim_vec_reset(self._handle, i, ctypes.byref(opts),
                                     _ptr(self.raw[i:i + 1])) != 0:
            raise self._error()
        self._done[i] = 0

    def step(self, actions, skip):
        """actions (n, 4); skip: uint8 (n,) or None. Updates raw; returns done flags (n,)."""
        # every level's fields, as cfsim_client.Env does: the library reads the run's level
        for level in ("attitude", "rates", "motors"):
            self._actions[:, list(_client.action_columns(level))] = actions
        if self._lib.cfsim_vec_step(self._handle, _ptr(self._actions),
                                    None if skip is None else _ptr(skip), _ptr(self.raw),
                                    _ptr(self._done)) != 0:
            raise self._error()
        return self._done.astype(bool)

    def close(self):
        if self._handle is not None:
            self._lib.cfsim_vec_close(self._handle)
            self._handle = None


class _LockstepCore:
    def __init__(self, scenario, sets, rate_hz, bin_dir=None):
        self._env = _client.Env(scenario, sets=sets, rate_hz=rate_hz, bin_dir=bin_dir)
        if self._env.vehicles != 1:
            self._env.close()
            raise _client.CfsimError("a task environment flies one vehicle; the scenario has %d"
                                     % self._env.vehicles)
        self.n = 1
        self.dt = self._env.dt
        self.episode_steps = None  # known after the first step
        self.raw = np.zeros((1, tasks.OBS_SIZE))

    def reset(self, i, seed, settings):
        obs, info = self._env.reset(seed=seed, settings=settings)
        self.raw[0] = obs

    def step(self, actions, skip):
        obs, done, info = self._env.step([float(x) for x in actions[0]])
        self.raw[0] = obs
        return np.array([done])

    def close(self):
        self._env.close()


def _seeds(seed, n):
    if seed is None:
        return [None] * n
    if np.ndim(seed) == 0:
        return [int(seed) + i for i in range(n)]
    if len(seed) != n:
        raise ValueError("reset: %d seeds for %d environments" % (len(seed), n))
    return [None if s is None else int(s) for s in seed]


class _PositionLevel:
    """The position action level (cfsim_position_* in libcfsim-client): set points to attitude
    actions with the firmware's position PIDs, one state per environment."""

    def __init__(self, n, rate_hz):
        self._lib = _client.load()
        err = ctypes.create_string_buffer(512)
        self._h = self._lib.cfsim_position_open(n, float(rate_hz), err, len(err))
        if not self._h:
            raise _client.CfsimError(err.value.decode(errors="replace"))
        self._setpoints = np.zeros((n, 4))
        self._out = np.zeros((n, _client.ACTION_DOUBLES))

    def reset(self, i, raw):
        self._lib.cfsim_position_reset(self._h, i, _ptr(raw[i:i + 1]))

    def act(self, setpoints, raw, skip):
        self._setpoints[:] = setpoints
        self._lib.cfsim_position_act(self._h, _ptr(self._setpoints), _ptr(raw),
                                     None if skip is None else _ptr(skip), _ptr(self._out))
        return self._out[:, 0:4].copy()

    def close(self):
        if self._h:
            self._lib.cfsim_position_close(self._h)
            self._h = None


class _Batch:
    """Task logic over a core: seeds, episodes, rewards, terminations, autoreset."""

    def __init__(self, core, task, action_level, max_steps):
        self.core = core
        self.task = task
        self.single_action_space = tasks.action_space(action_level)
        self.single_observation_space = tasks.observation_space()
        self.max_steps = max_steps
        self.n = core.n
        self.steps = np.zeros(self.n, dtype=np.int64)
        self.rngs = [np.random.default_rng() for _ in range(self.n)]
        self.prepared = False
        self.paths = [[] for _ in range(self.n)]  # positions flown this episode (render)
        self.position = _PositionLevel(self.n, 1.0 / core.dt) if action_level == "position" \
            else None

    def _prepare(self):
        if self.prepared:
            return
        steps = self.max_steps or self.core.episode_steps or int(round(60.0 / self.core.dt))
        self.task.prepare(self.core.dt, steps)
        self.prepared = True

    def reset_one(self, i):
        rng = self.rngs[i]
        seed = int(rng.integers(1, _SEED_LIMIT))
        self.core.reset(i, seed, self.task.start_settings(rng))
        if self.position is not None:
            self.position.reset(i, self.core.raw)
        self.steps[i] = 0
        self.paths[i] = [self.core.raw[i, 0:3].copy()]
        return seed

    def reset(self, seed=None):
        for i, s in enumerate(_seeds(seed, self.n)):
            if s is not None:
                self.rngs[i] = np.random.default_rng(s)
        self._prepare()
        episode_seeds = [self.reset_one(i) for i in range(self.n)]
        obs = self.task.observe(self.core.raw, self.steps)
        return obs, episode_seeds

    def step(self, actions, skip=None):
        a = np.asarray(actions, dtype=np.float64).reshape(self.n, -1)
        if a.shape[1] != self.single_action_space.shape[0]:
            raise ValueError("action: %d values per environment, %d expected"
                             % (a.shape[1], self.single_action_space.shape[0]))
        if not np.all(np.isfinite(a)):
            bad = int(np.flatnonzero(~np.all(np.isfinite(a), axis=1))[0])
            raise ValueError("action for environment %d is not finite: %s" % (bad, a[bad]))
        a = np.clip(a, self.single_action_space.low, self.single_action_space.high)
        if self.position is not None:
            a = self.position.act(a, self.core.raw, skip)
        done = self.core.step(a, skip)
        stepped = np.ones(self.n, dtype=bool) if skip is None else skip == 0
        self.steps[stepped] += 1
        reward, terminated = self.task.evaluate(self.core.raw, self.steps)
        limit = self.max_steps or self.core.episode_steps
        truncated = done | ((self.steps >= limit) if limit else False)
        truncated &= ~terminated
        for i in np.flatnonzero(stepped):
            self.paths[i].append(self.core.raw[i, 0:3].copy())
        return self.task.observe(self.core.raw, self.steps), reward, terminated, truncated

    def close(self):
        if self.position is not None:
            self.position.close()
        self.core.close()

    def render(self, i, width, height):
        path = np.ascontiguousarray(np.array(self.paths[i]), dtype=np.float64)
        ref = np.ascontiguousarray(self.task.reference_table[:max(int(self.steps[i]) + 1, 2)])
        target = np.ascontiguousarray(self.task.reference(self.steps[i]))
        rpy = np.ascontiguousarray(self.core.raw[i, 7:10])
        rgb = np.zeros((height, width, 3), dtype=np.uint8)
        rc = _client.load().cfsim_render(_ptr(path), len(path), _ptr(ref), len(ref), _ptr(target),
                                         _ptr(rpy), width, height, _ptr(rgb))
        if rc != 0:
            raise _client.CfsimError("render: %dx%d: 16..4096 pixels each way" % (width, height))
        return rgb


class CfsimVecEnv(_VectorBase):
    """num_envs environments of one task, stepped together in C (Gymnasium's vector API).

    step(actions) takes an array (num_envs, 4) and returns batched (obs, rewards, terminations,
    truncations, infos). Autoreset is Gymnasium's NEXT_STEP mode: after an environment's episode
    ended, the next step() resets it (its action is ignored; reward 0, not terminated or
    truncated) and returns its first observation. reset(seed=s) seeds environment i with s + i
    (or seed=[s0, s1, ...]); each environment then draws its episodes' seeds and starts from its
    own generator, so a run is reproducible bit for bit."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25, "autoreset_mode": _NEXT_STEP}

    def __init__(self, task="hover", num_envs=1, action_level="attitude",
                 scenario=DEFAULT_SCENARIO, sets=(), rate_hz=DEFAULT_RATE_HZ, threads=0,
                 max_steps=None, render_mode=None, **task_options):
        self.task = tasks.make_task(task, **task_options)
        sets = tasks.level_sets(action_level, sets)
        core = _VecCore(int(num_envs), scenario, sets, int(rate_hz), int(threads))
        self._b = _Batch(core, self.task, action_level, max_steps)
        self.num_envs = core.n
        self.dt = core.dt
        self.single_action_space = self._b.single_action_space
        self.single_observation_space = self._b.single_observation_space
        self.action_space = spaces.batch(self.single_action_space, self.num_envs)
        self.observation_space = spaces.batch(self.single_observation_space, self.num_envs)
        self.render_mode = render_mode
        self._needs_reset = np.zeros(self.num_envs, dtype=bool)
        self._skip = np.zeros(self.num_envs, dtype=np.uint8)
        self._started = False
        self.closed = False

    def reset(self, *, seed=None, options=None):
        if _gym is not None:  # gymnasium.vector.VectorEnv seeds its np_random from one int seed
            super().reset(seed=seed if seed is None or np.ndim(seed) == 0 else None)
        obs, seeds = self._b.reset(seed)
        self._needs_reset[:] = False
        self._started = True
        return obs, {"episode_seed": np.array(seeds, dtype=np.int64)}

    def step(self, actions):
        if not self._started:
            raise _client.CfsimError("step before reset")
        resets = np.flatnonzero(self._needs_reset)
        for i in resets:
            self._b.reset_one(i)
        self._skip[:] = self._needs_reset
        obs, reward, terminated, truncated = self._b.step(
            actions, self._skip if len(resets) else None)
        if len(resets):
            first = self._b.task.observe(self._b.core.raw[resets], self._b.steps[resets])
            obs[resets] = first
            reward[resets] = 0.0
            terminated[resets] = False
            truncated[resets] = False
        self._needs_reset = terminated | truncated
        return obs, reward, terminated, truncated, {}

    def render(self, env=0, width=320, height=240):
        """An RGB array (height, width, 3) of environment env's flight (side view, x-z)."""
        return self._b.render(env, width, height)

    def close(self, **kwargs):
        if not self.closed:
            self.closed = True
            self._b.close()

    def __del__(self):
        try:
            self.close()
        except Exception:  # noqa: BLE001 - interpreter shutdown
            pass
