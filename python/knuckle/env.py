"""FingerEnv: the finger as an environment with Gymnasium's API.

    env = knuckle.FingerEnv("models/pinch.yaml", world="quasi_static")   # or world="mujoco"
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(action)
    rgb = env.render()                                                    # (H, W, 3) uint8

- Actions: the paper's 8 lattice actions (Discrete(8), knuckle.action_names): +/-dP on knuckle 1,
  2 or 3 and +/-dT on the tendon, each an exact control change (paper Sec. III) of the
  scenario's problem.pressure_step_psi / tension_step_n. An action that would leave the control
  limits raises; info["action_mask"] says which are available.
- Observation: [theta1, theta2, theta3 (deg, as settled), P1, P2, P3 (psi), T (N)].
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
Gymnasium's spaces are used when gymnasium is importable, knuckle.spaces (plain NumPy) otherwise.
"""
import numbers
import os

import numpy as np

from . import _knuckle

try:
    import gymnasium as _gym
    from gymnasium import spaces as _spaces
    _Base = _gym.Env
except ImportError:
    _gym = None
    from . import spaces as _spaces
    _Base = object


class FingerEnv(_Base):
    """One finger on the lattice of the paper's 8 actions, in the Eq. 1 world or in MuJoCo; the
    module's docstring (knuckle.env) says what its actions, observations and rewards are."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, scenario, world="quasi_static", render_mode="rgb_array", render_size=(320, 240)):
        from . import load_scenario, InputError
        if isinstance(scenario, (str, os.PathLike)):
            scenario = load_scenario(scenario)
        if render_mode not in (None, "rgb_array"):
            raise InputError(f"FingerEnv: render_mode: expected 'rgb_array' or None, got {render_mode!r}")
        w, h = render_size
        low, top = _knuckle.render_limits["min_pixels"], _knuckle.render_limits["max_pixels"]
        if not all(isinstance(v, numbers.Integral) and not isinstance(v, bool) and low <= v <= top for v in (w, h)):
            raise InputError(f"FingerEnv: render_size: expected (width, height) in pixels, each in [{low}, {top}], "
                             f"got {render_size!r}")
        self._env = _knuckle._Env(scenario, world)
        self.scenario = scenario
        self.world = world
        self.render_mode = render_mode
        self.render_size = (int(w), int(h))
        self.action_names = list(_knuckle.action_names)
        self.action_space = _spaces.Discrete(len(self.action_names))
        p, t = scenario.pressure_max_psi, scenario.tension_max_n
        self.observation_space = _spaces.Box(np.array([-180.0] * 3 + [0.0] * 4),
                                             np.array([180.0] * 3 + [p] * 3 + [t]), dtype=np.float64)
        self._started = False

    def reset(self, *, seed=None, options=None):
        if _gym is not None:
            super().reset(seed=seed)
        if seed is not None and (not isinstance(seed, numbers.Integral) or isinstance(seed, bool)
                                 or not 0 <= seed <= 2 ** 53):
            from . import InputError
            raise InputError(f"FingerEnv.reset: seed: expected a whole number in [0, 2^53], got {seed!r}")
        self._env.reset(None if seed is None else int(seed))
        self._started = True
        return self._obs(), self._info()

    def step(self, action):
        from . import InputError
        if not self._started:
            raise RuntimeError("FingerEnv.step() before reset()")
        if isinstance(action, np.ndarray) and action.shape == ():
            action = action.item()
        if (isinstance(action, (bool, np.bool_)) or not isinstance(action, (numbers.Integral, np.integer))
                or not 0 <= action < len(self.action_names)):
            raise InputError(f"FingerEnv.step: action: expected an integer in [0, {len(self.action_names)}) "
                             f"(FingerEnv.action_names), got {action!r}")
        self._env.step(int(action))
        return self._obs(), self._env.reward, self._env.terminated, self._env.truncated, self._info()

    def render(self):
        if self.render_mode is None:
            return None
        return self._env.render(*self.render_size)

    def action_mask(self):
        return np.array([self._env.available(a) for a in range(len(self.action_names))], dtype=np.int8)

    @property
    def seed(self):
        """The seed of the current run (its world's draws)."""
        return self._env.seed

    @property
    def trace(self):
        """The run so far as NumPy columns (as Result.trace; copied, since it grows)."""
        return self._env.trace

    def close(self):
        pass

    def _obs(self):
        return np.concatenate([self._env.theta_deg, self._env.p_psi, [self._env.t_n]])

    def _info(self):
        row = self._env.last_row
        return {
            "step": self._env.steps,
            "action_mask": self.action_mask(),
            "step_cost_positive_work_nmm": row["cost_positive_work_nmm"] if row["step"] > 0 else 0.0,
            "step_cost_eq2_nmm": row["cost_eq2_nmm"] if row["step"] > 0 else 0.0,
            "cost_positive_work_nmm": row["cum_positive_work_nmm"],
            "cost_eq2_nmm": row["cum_eq2_nmm"],
            "theta_pred_deg": row["theta_pred_deg"],
            "goal_deg": self.scenario.goal_deg,
            "unreachable": self._env.unreachable,
        }
