"""FingerEnv: the finger as an environment with Gymnasium's API (https://gymnasium.farama.org/api/env/).

    env = knuckle.FingerEnv("models/pinch.yaml", world="quasi_static", render_mode="rgb_array")
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(action)
    rgb = env.render()                                                    # (H, W, 3) uint8

or `knuckle.make("knuckle/FingerPinch-v0")` / `gymnasium.make("knuckle/FingerPinch-v0")` (registry.py).

- Actions: the 2N + 2 lattice actions of the scenario's N-knuckle finger (Discrete(2N + 2),
  env.action_names; the paper's N = 3 gives 8, knuckle.action_names): +/-dP on knuckle 1 … N
  and +/-dT on the tendon, each an exact control change (paper Sec. III) of the
  scenario's problem.pressure_step_psi / tension_step_n. Every action of the space can be stepped,
  as Gymnasium's API promises: one that would leave the control limits leaves that control where
  it is, costs nothing, still counts as a step, and says so (info["action_applied"] False).
  info["action_mask"] says which actions change the controls. strict_actions=True raises
  knuckle.InputError for such an action instead (the CLI's planners never take one).
- Observation: [theta1 … thetaN (deg, the reading as settled), P1 … PN (psi), T (N)], 2N + 1
  numbers, float64; info["theta_rad"] is the same reading in radians, unrounded (what knuckle.Planner reads).
- Reward: minus the step's cost in the scenario's problem.cost (positive work or Eq. 2 as printed,
  N mm), on the observed angles, as the CLI charges it; the planner's step penalty is the
  planner's device and is not part of it.
- terminated: the goal test passes (every joint within goal.tolerance_deg); truncated: the
  scenario's planner.step_cap steps without it.
- World: "quasi_static" is Eq. 1 (knuckle plan's world), "mujoco" the MuJoCo plant (knuckle
  episode's); either with the scenario's plant.noise: the stiffness error redrawn per step, or
  drawn once per run (per_episode). reset(seed=N) seeds the world's draws as
  planner.seed = N does in the CLI, so the CLI's actions replayed here give its costs exactly;
  reset() without a seed takes the scenario's planner.seed the first time and the next seed after
  the last one every further time (env.seed says which), so runs differ and stay reproducible.
  The seed also seeds env.np_random, as Gymnasium's reset does.
- Pickling and copy.deepcopy: by the scenario (its YAML, exact) and the run (its seed and the
  actions stepped since reset, replayed on restore), so a restored environment continues exactly.
Gymnasium's spaces are used when gymnasium is importable, knuckle.spaces (plain NumPy) otherwise.
"""
import numbers
import os

import numpy as np

from . import _knuckle



class NoGymnasium:
    """What gymnasium.Env (and its VectorEnv) give an environment, for when Gymnasium is not
    importable: `np_random`, a generator that a seeded reset seeds; `unwrapped`; `spec`."""
    _np_random = None
    spec = None

    @property
    def np_random(self):
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    @property
    def unwrapped(self):
        return self


try:
    import gymnasium as _gym
    from gymnasium import spaces as _spaces
    _Base = _gym.Env
except ImportError:
    _gym = None
    from . import spaces as _spaces
    _Base = NoGymnasium

_WORLDS = ("quasi_static", "mujoco")


def _checked_scenario(scenario, overrides, where):
    from . import load_scenario, InputError
    if isinstance(scenario, (str, os.PathLike)):
        return load_scenario(scenario, overrides)
    if not isinstance(scenario, _knuckle.Scenario):
        raise InputError(f"{where}: scenario: expected a path to a scenario YAML file or a knuckle.Scenario, "
                         f"got {scenario!r}")
    if overrides:
        raise InputError(f"{where}: overrides: give them with a path (knuckle.load_scenario(path, overrides) "
                         f"makes a Scenario with them)")
    return scenario


def _checked_world(world, where):
    if world not in _WORLDS:
        from . import InputError
        raise InputError(f"{where}: world: expected 'quasi_static' or 'mujoco', got {world!r}")
    return world


def _observation_space(bounds):
    low, high = bounds
    return _spaces.Box(np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64), dtype=np.float64)


class FingerEnv(_Base):
    """One finger on the lattice of its 2N + 2 actions, in the Eq. 1 world or in MuJoCo; the
    module's docstring (knuckle.env) says what its actions, observations and rewards are."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, scenario, world="quasi_static", render_mode=None, render_size=(320, 240),
                 strict_actions=False, overrides=None):
        from . import InputError
        scenario = _checked_scenario(scenario, overrides, "FingerEnv")
        _checked_world(world, "FingerEnv")
        if render_mode not in (None, "rgb_array"):
            raise InputError(f"FingerEnv: render_mode: expected 'rgb_array' or None (the environment draws "
                             f"headless, OSMesa), got {render_mode!r}")
        try:
            w, h = render_size
        except (TypeError, ValueError):
            w = h = None
        low, top = _knuckle.render_limits["min_pixels"], _knuckle.render_limits["max_pixels"]
        if not all(isinstance(v, numbers.Integral) and not isinstance(v, bool) and low <= v <= top for v in (w, h)):
            raise InputError(f"FingerEnv: render_size: expected (width, height) in pixels, each in [{low}, {top}], "
                             f"got {render_size!r}")
        if not isinstance(strict_actions, bool):
            raise InputError(f"FingerEnv: strict_actions: expected True or False, got {strict_actions!r}")
        self._env = _knuckle._Env(scenario, world, strict_actions)
        self.scenario = scenario
        self.world = world
        self.strict_actions = strict_actions
        self.render_mode = render_mode
        self.render_size = (int(w), int(h))
        self.metadata = dict(type(self).metadata, render_fps=scenario.render_fps)
        self.action_names = list(_knuckle._action_names(scenario.knuckles))
        self.action_space = _spaces.Discrete(len(self.action_names))
        self.observation_space = _observation_space(self._env.observation_bounds)

    def reset(self, *, seed=None, options=None):
        from . import InputError
        if seed is not None and (not isinstance(seed, (numbers.Integral, np.integer)) or isinstance(seed, (bool, np.bool_))
                                 or not 0 <= seed <= _knuckle.max_seed):
            raise InputError(f"FingerEnv.reset: seed: expected None or a whole number in [0, {_knuckle.max_seed}], "
                             f"got {seed!r}")
        if options:
            raise InputError(f"FingerEnv.reset: options: expected None or {{}} (the environment takes none), got {options!r}")
        if _gym is not None:
            super().reset(seed=None if seed is None else int(seed))
        elif seed is not None:
            self._np_random = np.random.default_rng(int(seed))
        return self._env.reset_result(None if seed is None else int(seed))

    def step(self, action):
        from . import InputError
        if not self._env.started:
            raise RuntimeError("FingerEnv.step() before reset()")
        if isinstance(action, np.ndarray) and action.shape == ():
            action = action.item()
        if (isinstance(action, (bool, np.bool_)) or not isinstance(action, (numbers.Integral, np.integer))
                or not 0 <= action < len(self.action_names)):
            raise InputError(f"FingerEnv.step: action: expected an integer in [0, {len(self.action_names)}) "
                             f"(FingerEnv.action_names), got {action!r}")
        return self._env.step_result(int(action))  # taken under one lock: a consistent five

    def render(self):
        if self.render_mode is None:
            return None
        return self._env.render(*self.render_size)

    def action_mask(self):
        """Which of the 2N + 2 actions change the controls here (1) and which are no-ops at a limit (0)."""
        return self._env.action_mask

    @property
    def seed(self):
        """The seed of the current run (its world's draws)."""
        return self._env.seed

    @property
    def trace(self):
        """The run so far as NumPy columns (as Result.trace; copied, since it grows)."""
        return self._env.trace

    def close(self):
        """Frees the renderer (its OSMesa context); the environment stays usable."""
        self._env.close()

    def __getstate__(self):
        state = self.__dict__.copy()
        env = state.pop("_env")
        state["_run"] = (env.seed, list(env.actions)) if env.started else None
        return state

    def __setstate__(self, state):
        run = state.pop("_run")
        self.__dict__.update(state)
        self._env = _knuckle._Env(self.scenario, self.world, self.strict_actions)
        if run is not None:  # the same seed and actions: the same run, to the bit
            seed, actions = run
            self._env.reset(seed)
            for a in actions:
                self._env.step(a)

    def __repr__(self):
        return f"<FingerEnv {self.scenario.goal_name} in {self.world} from {self.scenario.source}>"
