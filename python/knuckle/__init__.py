"""knuckle: energy-optimal control of a variable-stiffness tendon-driven finger.

The C++ core (quasi-static model, MCTS, exact lattice optimum, the MuJoCo closed loop, OSMesa
rendering) with a Python face:

    import knuckle
    s = knuckle.load_scenario(knuckle.models_dir() / "pinch.yaml", {"planner.iterations": 100})
    r = knuckle.plan(s)                      # knuckle plan; knuckle.optimal(s), knuckle.episode(s)
    r.cost_positive_work_nmm, r.trace["theta_deg"]   # NumPy views of the C++ trace (no copy)
    env = knuckle.make("knuckle/FingerPinchMujoco-v0")   # Gymnasium's API (or gymnasium.make)
    planner = knuckle.Planner(s, world="mujoco")         # the closed loop's MCTS, one action a call
    envs = knuckle.VectorFingerEnv(64, s)                # 64 environments stepped in C++

Installed with `pip install .` (docs/install.md), or without installing: PYTHONPATH=build/python
/usr/bin/python3 your_script.py (Debian's python3, the interpreter whose numpy and pybind11 apt
installed). Bad input raises knuckle.InputError (a ValueError) with the message the command line
prints: the file, the key and what was expected. Importing knuckle registers its environments with
Gymnasium when Gymnasium is importable (registry.py).
"""
import json as _json
import math as _math
import os as _os
import numbers as _numbers

from . import _knuckle
from ._knuckle import InputError, Result, Scenario, action_names, mujoco_version

__all__ = ["InputError", "Result", "Scenario", "FingerEnv", "Planner", "PlannerStopped", "VectorFingerEnv",
           "action_names", "episode", "load_scenario", "make", "models_dir", "mujoco_version", "optimal", "plan",
           "registered", "render"]


def _yaml_value(key, value):
    """A Python value as the YAML text of a scenario key (JSON is YAML)."""
    try:
        import numpy as np
        if isinstance(value, np.ndarray):
            value = value.tolist()
        elif isinstance(value, np.generic):
            value = value.item()
    except ImportError:  # numpy is a dependency of the bindings, but a plain value needs none
        pass
    if isinstance(value, tuple):
        value = list(value)

    def plain(v):
        if isinstance(v, bool) or isinstance(v, str):
            return True
        if isinstance(v, _numbers.Real):
            return _math.isfinite(v)
        return isinstance(v, list) and all(plain(x) for x in v)

    if not plain(value):
        raise InputError(f"overrides: key '{key}': expected a finite number, a bool, a string or a list of "
                         f"them, got {value!r} ({type(value).__name__})")
    return _json.dumps(value)


def load_scenario(path, overrides=None):
    """Reads and validates a scenario file, with `overrides` ({"section.key": value}) set over it.

    Every key of the file format can be overridden (docs/cli.md, "Scenarios"); each is checked as the
    file's own keys are, and an error names the override.
    """
    settings = []
    for key, value in (overrides or {}).items():
        if not isinstance(key, str):
            raise InputError(f"overrides: {key!r}: expected a key 'section.name' as a string")
        settings.append((key, _yaml_value(key, value)))
    return _knuckle._load_scenario(_os.fspath(path), settings)


def _scenario(s):
    return load_scenario(s) if isinstance(s, (str, _os.PathLike)) else s


def plan(scenario):
    """MCTS in a receding horizon on the quasi-static world, as `knuckle plan` (GIL released)."""
    return _knuckle.plan(_scenario(scenario))


def optimal(scenario):
    """The exact reference, as `knuckle optimal`: the lattice optimum (Dijkstra, positive work) at
    sigma 0; with plant.noise "per_episode" (and sigma > 0) the oracle, the optimum knowing the world's
    draw; with noise per action the lattice MDP's best angle-blind policy, run on the seed's draws."""
    return _knuckle.optimal(_scenario(scenario))


def episode(scenario):
    """The closed loop in MuJoCo: plan on Eq. 1, execute, observe, replan, as `knuckle episode`."""
    return _knuckle.episode(_scenario(scenario))


def render(scenario, result, *, width=320, height=240, frames_per_step=1, mp4=None, gif=None):
    """Draws a result's steps headless (OSMesa).

    With `mp4` or `gif`, writes that file as `knuckle render` does (ffmpeg; the scenario's fps)
    and returns None; otherwise returns the frames as a uint8 array (frames, height, width, 3):
    the start, then `frames_per_step` frames per step (poses interpolated for display).
    """
    scenario = _scenario(scenario)
    lim = _knuckle.render_limits  # the C++ side checks them again, as `knuckle render` does
    for name, v, low, top in (("width", width, lim["min_pixels"], lim["max_pixels"]),
                              ("height", height, lim["min_pixels"], lim["max_pixels"]),
                              ("frames_per_step", frames_per_step, 1, lim["max_frames_per_step"])):
        if not isinstance(v, _numbers.Integral) or isinstance(v, bool) or not low <= v <= top:
            raise InputError(f"render: {name}: expected a whole number in [{low}, {top}], got {v!r}")
    return _knuckle._render(scenario, result, int(width), int(height), int(frames_per_step),
                            _os.fspath(mp4) if mp4 else "", _os.fspath(gif) if gif else "")


from ._paths import models_dir  # noqa: E402
from .env import FingerEnv  # noqa: E402  (it uses load_scenario)
from .agent import Planner, PlannerStopped  # noqa: E402
from .vector import VectorFingerEnv  # noqa: E402
from .registry import make  # noqa: E402
from . import registry as _registry  # noqa: E402


def registered():
    """The ids knuckle.make (and gymnasium.make, with Gymnasium) builds."""
    return sorted(_registry.ENVIRONMENTS)


_registry.register_with_gymnasium()
