"""cfsim.client: fly a cfsim object from Python, one lockstep step at a time.

A thin ctypes binding of libcfsim-client (clients/client/cfsim_client.h and cfsim_vec.h); it
needs Debian's python3 and nothing else. (cfsim.make and cfsim.make_vec build the Gymnasium
environments on top of it.) The low-level distributed run:

    with Env("policy/hover") as env:
        obs, info = env.reset(seed=1)
        done = False
        while not done:
            obs, done, info = env.step([roll_deg, pitch_deg, yaw_deg, thrust_pwm])

obs is a flat list of OBS_SIZE floats per vehicle (vehicle-major): position (3, m), quaternion
(4, xyzw), roll/pitch/yaw (3, deg), velocity (3, m/s), body rates (3, rad/s). An action is 4
floats per vehicle, read at the scenario's action level (run.action): attitude (the default),
desired roll, pitch, yaw (deg) and thrust (PWM counts, 0..65535); rates, desired roll, pitch,
yaw rates (deg/s) and thrust; motors, M1..M4 (PWM counts). Errors raise CfsimError with the
library's message; a NaN action is refused before anything is sent.
"""

import ctypes
import ctypes.util
import os

OBS_SIZE = 16
ACTION_SIZE = 4
OBS_NAMES = ("x", "y", "z", "qx", "qy", "qz", "qw", "roll", "pitch", "yaw",
             "vx", "vy", "vz", "wx", "wy", "wz")

_c_double_p = ctypes.POINTER(ctypes.c_double)


class _Observation(ctypes.Structure):
    _fields_ = [("pos_m", ctypes.c_double * 3), ("quat_xyzw", ctypes.c_double * 4),
                ("rpy_deg", ctypes.c_double * 3), ("vel_ms", ctypes.c_double * 3),
                ("omega_rads", ctypes.c_double * 3)]


class _Action(ctypes.Structure):
    _fields_ = [("rpy_deg", ctypes.c_double * 3), ("thrust_pwm", ctypes.c_double),
                ("target_pos_m", ctypes.c_double * 3), ("rate_dps", ctypes.c_double * 3),
                ("motor_pwm", ctypes.c_double * 4)]


# cfsim_action as doubles (the vector environment's batch rows): where each level's 4 values go
ACTION_DOUBLES = 14
_ACTION_COLUMNS = {"attitude": (0, 1, 2, 3), "rates": (7, 8, 9, 3), "motors": (10, 11, 12, 13)}


def action_columns(level):
    """The cfsim_action columns (as doubles) that the 4 values of action level take."""
    return _ACTION_COLUMNS[level]


class _ResetOptions(ctypes.Structure):
    _fields_ = [("seed", ctypes.c_uint64), ("settings", ctypes.POINTER(ctypes.c_char_p)),
                ("n_settings", ctypes.c_int)]


class _Config(ctypes.Structure):
    _fields_ = [("scenario", ctypes.c_char_p), ("sets", ctypes.POINTER(ctypes.c_char_p)),
                ("n_sets", ctypes.c_int), ("run_dir", ctypes.c_char_p),
                ("bin_dir", ctypes.c_char_p), ("name", ctypes.c_char_p),
                ("rate_hz", ctypes.c_uint32), ("join", ctypes.c_int)]


class _VecConfig(ctypes.Structure):
    _fields_ = [("scenario", ctypes.c_char_p), ("sets", ctypes.POINTER(ctypes.c_char_p)),
                ("n_sets", ctypes.c_int), ("n_envs", ctypes.c_int), ("rate_hz", ctypes.c_uint32),
                ("n_threads", ctypes.c_int), ("name", ctypes.c_char_p)]


class CfsimError(RuntimeError):
    """A failed call of libcfsim-client; the message says what was wrong."""


_HERE = os.path.dirname(os.path.abspath(__file__))
try:  # written by cmake --install: the prefix's layout
    from . import _install
    _PREFIX = os.path.normpath(os.path.join(_HERE, "..", *[".."] * len(
        _install.PY_DIR.split("/"))))
except ImportError:  # the source tree: clients/python/cfsim
    _install = None
    _SOURCE_ROOT = os.path.normpath(os.path.join(_HERE, "..", "..", ".."))


def _installed():
    return _install is not None


def _find_library():
    env = os.environ.get("CFSIM_CLIENT_LIB")
    if env:
        return env
    if _installed():
        return os.path.join(_PREFIX, _install.LIB_DIR, "libcfsim-client.so")
    built = os.path.join(_SOURCE_ROOT, "build", "lib", "libcfsim-client.so")
    if os.path.exists(built):
        return built
    # e.g. pip-installed package beside a system-wide library
    return ctypes.util.find_library("cfsim-client") or built


def _library_root():
    """The build directory or install prefix that $CFSIM_CLIENT_LIB lives in (its lib/'s
    parent), for a package installed apart from it (pip); None if that is not a cfsim layout."""
    lib = os.environ.get("CFSIM_CLIENT_LIB")
    if not lib:
        return None
    root = os.path.dirname(os.path.dirname(os.path.abspath(lib)))
    return root if os.path.isdir(os.path.join(root, "bin")) else None


def default_bin_dir():
    """Where the cfsim programs are: $CFSIM_BIN, the install's bin/, the bin/ beside
    $CFSIM_CLIENT_LIB's lib/ (a pip-installed package) or the build's bin/."""
    if os.environ.get("CFSIM_BIN"):
        return os.environ["CFSIM_BIN"]
    if _installed():
        return os.path.join(_PREFIX, _install.BIN_DIR)
    root = _library_root()
    if root:
        return os.path.join(root, "bin")
    return os.path.join(_SOURCE_ROOT, "build", "bin")


def _use_installed_scenarios():
    # the in-process vector environment reads the built-in scenarios from here: the install's,
    # or those of the install prefix $CFSIM_CLIENT_LIB is in (a build tree's library knows its
    # source tree's by itself)
    if os.environ.get("CFSIM_SCENARIO_DIR"):
        return
    if _installed():
        os.environ["CFSIM_SCENARIO_DIR"] = os.path.join(_PREFIX, _install.DATA_DIR, "scenarios")
        return
    root = _library_root()
    if root and os.path.isdir(os.path.join(root, "share", "cfsim", "scenarios")):
        os.environ["CFSIM_SCENARIO_DIR"] = os.path.join(root, "share", "cfsim", "scenarios")


_lib = None


def load():
    """The loaded libcfsim-client (ctypes), with every function's prototype."""
    return _load()


def _load():
    global _lib
    if _lib is not None:
        return _lib
    path = _find_library()
    try:
        lib = ctypes.CDLL(path)
    except OSError as e:
        raise CfsimError("cannot load libcfsim-client (%s): %s; build it with ./cfsim, or set "
                         "CFSIM_CLIENT_LIB" % (path, e)) from None
    lib.cfsim_client_open.restype = ctypes.c_void_p
    lib.cfsim_client_open.argtypes = [ctypes.POINTER(_Config), ctypes.c_char_p, ctypes.c_size_t]
    lib.cfsim_client_vehicles.argtypes = [ctypes.c_void_p]
    lib.cfsim_client_dt.restype = ctypes.c_double
    lib.cfsim_client_dt.argtypes = [ctypes.c_void_p]
    lib.cfsim_client_episode.restype = ctypes.c_uint32
    lib.cfsim_client_episode.argtypes = [ctypes.c_void_p]
    lib.cfsim_client_run_dir.restype = ctypes.c_char_p
    lib.cfsim_client_run_dir.argtypes = [ctypes.c_void_p]
    lib.cfsim_client_reset.argtypes = [ctypes.c_void_p, ctypes.POINTER(_ResetOptions),
                                       ctypes.POINTER(_Observation), _c_double_p]
    lib.cfsim_client_step.argtypes = [ctypes.c_void_p, ctypes.POINTER(_Action),
                                      ctypes.POINTER(_Observation), _c_double_p,
                                      ctypes.POINTER(ctypes.c_int)]
    lib.cfsim_client_error.restype = ctypes.c_char_p
    lib.cfsim_client_error.argtypes = [ctypes.c_void_p]
    lib.cfsim_client_close.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_size_t]
    lib.cfsim_vec_open.restype = ctypes.c_void_p
    lib.cfsim_vec_open.argtypes = [ctypes.POINTER(_VecConfig), ctypes.c_char_p, ctypes.c_size_t]
    lib.cfsim_vec_envs.argtypes = [ctypes.c_void_p]
    lib.cfsim_vec_dt.restype = ctypes.c_double
    lib.cfsim_vec_dt.argtypes = [ctypes.c_void_p]
    lib.cfsim_vec_episode_steps.restype = ctypes.c_int64
    lib.cfsim_vec_episode_steps.argtypes = [ctypes.c_void_p]
    lib.cfsim_vec_time.restype = ctypes.c_double
    lib.cfsim_vec_time.argtypes = [ctypes.c_void_p, ctypes.c_int]
    lib.cfsim_vec_episode.restype = ctypes.c_uint32
    lib.cfsim_vec_episode.argtypes = [ctypes.c_void_p, ctypes.c_int]
    lib.cfsim_vec_reset.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(_ResetOptions),
                                    ctypes.c_void_p]
    lib.cfsim_vec_step.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p,
                                   ctypes.c_void_p, ctypes.c_void_p]
    lib.cfsim_vec_error.restype = ctypes.c_char_p
    lib.cfsim_vec_error.argtypes = [ctypes.c_void_p]
    lib.cfsim_vec_close.argtypes = [ctypes.c_void_p]
    lib.cfsim_reference.argtypes = [ctypes.c_char_p, ctypes.c_double, _c_double_p]
    lib.cfsim_render.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p, ctypes.c_int,
                                 ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int, ctypes.c_int,
                                 ctypes.c_void_p]
    lib.cfsim_position_open.restype = ctypes.c_void_p
    lib.cfsim_position_open.argtypes = [ctypes.c_int, ctypes.c_double, ctypes.c_char_p,
                                        ctypes.c_size_t]
    lib.cfsim_position_reset.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p]
    lib.cfsim_position_act.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p,
                                       ctypes.c_void_p, ctypes.c_void_p]
    lib.cfsim_position_close.argtypes = [ctypes.c_void_p]
    _use_installed_scenarios()
    _lib = lib
    return lib


def _texts(items):
    items = [s.encode() if isinstance(s, str) else bytes(s) for s in items]
    arr = (ctypes.c_char_p * max(len(items), 1))(*items)
    return arr, len(items)


def _flatten(obs, n):
    out = []
    for v in range(n):
        o = obs[v]
        out.extend(o.pos_m)
        out.extend(o.quat_xyzw)
        out.extend(o.rpy_deg)
        out.extend(o.vel_ms)
        out.extend(o.omega_rads)
    return out


class Env:
    """One cfsim run with this program as its agnostic participant (see cfsim_client.h)."""

    def __init__(self, scenario="policy/hover", sets=(), run_dir=None, bin_dir=None,
                 name="policy", rate_hz=0, join=False):
        lib = _load()
        self._lib = lib
        self._handle = None
        self._sets, n_sets = _texts(sets)
        enc = lambda s: s.encode() if s is not None else None
        if bin_dir is None and _installed():
            bin_dir = default_bin_dir()
        cfg = _Config(enc(scenario), self._sets, n_sets, enc(run_dir), enc(bin_dir), enc(name),
                      rate_hz, 1 if join else 0)
        err = ctypes.create_string_buffer(1024)
        handle = lib.cfsim_client_open(ctypes.byref(cfg), err, len(err))
        if not handle:
            raise CfsimError(err.value.decode(errors="replace"))
        self._handle = handle
        self.vehicles = lib.cfsim_client_vehicles(handle)
        self.dt = lib.cfsim_client_dt(handle)
        self.run_dir = lib.cfsim_client_run_dir(handle).decode()
        self._obs = (_Observation * self.vehicles)()
        self._actions = (_Action * self.vehicles)()

    def _check(self, rc):
        if rc != 0:
            raise CfsimError(self._lib.cfsim_client_error(self._handle).decode(errors="replace"))

    @property
    def episode(self):
        return self._lib.cfsim_client_episode(self._handle)

    def reset(self, seed=None, settings=()):
        """Start an episode; returns (obs, info). Without arguments the first call gives
        episode 0 as started and later calls repeat it; seed and settings
        ("physics.mass=0.03", "run.start_z=0.8") make the next one differ."""
        t = ctypes.c_double()
        if seed is None and not settings:
            opts = None
        else:
            arr, n = _texts(settings)
            opts = ctypes.byref(_ResetOptions(seed if seed is not None else 1, arr, n))
        self._check(self._lib.cfsim_client_reset(self._handle, opts, self._obs, ctypes.byref(t)))
        return _flatten(self._obs, self.vehicles), {"time": t.value, "episode": self.episode}

    def step(self, action):
        """Send ACTION_SIZE floats per vehicle; returns (obs, done, info)."""
        if len(action) != ACTION_SIZE * self.vehicles:
            raise CfsimError("action has %d values, %d expected (%d per vehicle)"
                             % (len(action), ACTION_SIZE * self.vehicles, ACTION_SIZE))
        for v in range(self.vehicles):
            a = self._actions[v]
            x = [float(x) for x in action[ACTION_SIZE * v:ACTION_SIZE * (v + 1)]]
            # every level's fields: the library reads those of the run's action level
            a.rpy_deg[0], a.rpy_deg[1], a.rpy_deg[2], a.thrust_pwm = x
            a.rate_dps[0], a.rate_dps[1], a.rate_dps[2] = x[0:3]
            a.motor_pwm[0], a.motor_pwm[1], a.motor_pwm[2], a.motor_pwm[3] = x
        t = ctypes.c_double()
        done = ctypes.c_int()
        self._check(self._lib.cfsim_client_step(self._handle, self._actions, self._obs,
                                                ctypes.byref(t), ctypes.byref(done)))
        return (_flatten(self._obs, self.vehicles), bool(done.value),
                {"time": t.value, "episode": self.episode})

    def close(self):
        """End the run (its log is closed as completed) and stop its processes."""
        if self._handle is None:
            return
        err = ctypes.create_string_buffer(1024)
        rc = self._lib.cfsim_client_close(self._handle, err, len(err))
        self._handle = None
        if rc != 0:
            raise CfsimError(err.value.decode(errors="replace"))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __del__(self):
        if getattr(self, "_handle", None) is not None:
            try:
                self.close()
            except CfsimError:
                pass
