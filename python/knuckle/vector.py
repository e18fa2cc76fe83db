"""VectorFingerEnv: n finger environments stepped together in C++, with Gymnasium's VectorEnv API
(https://gymnasium.farama.org/api/vector/).

    envs = knuckle.VectorFingerEnv(64, "models/pinch.yaml", world="quasi_static")
    obs, infos = envs.reset(seed=0)                   # obs: (64, 7); environment i seeded 0 + i
    obs, rewards, terminations, truncations, infos = envs.step(actions)   # actions: (64,) ints

- Each environment is a FingerEnv's C++ core (same actions, observations, rewards, costs); the
  batch steps on a pool of `threads` threads (0: the machine's cores) with the GIL released.
  Each environment's draws come from its own seed, so the thread count does not change a result.
- Autoreset as Gymnasium 1.x defines by default (metadata["autoreset_mode"], NEXT_STEP): the step
  after an environment terminated or was truncated resets it, ignores its action and returns the
  reset's observation, reward 0, and neither flag.
- Seeds: reset(seed=s) seeds environment i with s + i (Gymnasium's rule); a list gives one each.
  Unseeded, environment i's first run takes planner.seed + i and every later run (an autoreset
  among them) its last seed + n, so no two runs share a seed. infos["seed"] says which.
- infos, each key with its "_key" mask (Gymnasium's convention): "seed" (each environment's run's
  seed, new after an autoreset) and "action_mask" (n × 8); after a step also "action_applied" (an
  action at a control limit is a no-op, as in FingerEnv; an autoreset is not applied).
- gymnasium.make_vec("knuckle/FingerPinch-v0", num_envs=n) builds this class (the registry's
  vector_entry_point); vectorization_mode="sync" or "async" builds Gymnasium's over FingerEnv.
Not picklable. Python threads may share one: each call holds its lock, so they run one after another.
"""
import numbers

import numpy as np

from . import _knuckle
from .env import NoGymnasium, _checked_scenario, _checked_world, _observation_space

try:
    import gymnasium as _gym
    from gymnasium import spaces as _spaces
    from gymnasium.vector import VectorEnv as _Base
    try:
        from gymnasium.vector import AutoresetMode as _AutoresetMode
        _NEXT_STEP = _AutoresetMode.NEXT_STEP
    except ImportError:  # Gymnasium before 1.0 names no modes
        _NEXT_STEP = "NextStep"
except ImportError:
    _gym = None
    from . import spaces as _spaces
    _Base = NoGymnasium
    _NEXT_STEP = "NextStep"


class VectorFingerEnv(_Base):
    """n FingerEnv cores stepped as one batch (module knuckle.vector)."""

    metadata = {"autoreset_mode": _NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs, scenario, world="quasi_static", threads=0, strict_actions=False, overrides=None,
                 max_episode_steps=None):
        from . import InputError, load_scenario
        if max_episode_steps is not None:  # gymnasium.make_vec passes its spec's; it is the step cap
            if not isinstance(max_episode_steps, numbers.Integral) or isinstance(max_episode_steps, bool):
                raise InputError(f"VectorFingerEnv: max_episode_steps: expected a whole number, got {max_episode_steps!r}")
            if isinstance(scenario, _knuckle.Scenario):
                if max_episode_steps != scenario.step_cap:
                    raise InputError(f"VectorFingerEnv: max_episode_steps: {max_episode_steps} differs from the "
                                     f"scenario's planner.step_cap {scenario.step_cap}: give the scenario's path, or "
                                     f"set planner.step_cap")
            else:
                scenario = load_scenario(scenario, dict(overrides or {}, **{"planner.step_cap": int(max_episode_steps)}))
                overrides = None
        scenario = _checked_scenario(scenario, overrides, "VectorFingerEnv")
        _checked_world(world, "VectorFingerEnv")
        if not isinstance(strict_actions, bool):
            raise InputError(f"VectorFingerEnv: strict_actions: expected True or False, got {strict_actions!r}")
        self._v = _knuckle._VectorEnv(scenario, world, num_envs, threads, strict_actions)
        self.scenario = scenario
        self.world = world
        self.num_envs = self._v.num_envs
        self.render_mode = None
        single = _knuckle._Env(scenario, world, strict_actions)
        actions = len(_knuckle._action_names(scenario.knuckles))
        self.single_action_space = _spaces.Discrete(actions)
        self.single_observation_space = _observation_space(single.observation_bounds)
        self.action_space = _spaces.MultiDiscrete(np.full(self.num_envs, actions))
        low, high = single.observation_bounds
        self.observation_space = _spaces.Box(np.tile(low, (self.num_envs, 1)), np.tile(high, (self.num_envs, 1)),
                                             dtype=np.float64)
        self._started = False

    @property
    def threads(self):
        return self._v.threads

    def reset(self, *, seed=None, options=None):
        from . import InputError
        if options:
            raise InputError(f"VectorFingerEnv.reset: options: expected None or {{}}, got {options!r}")
        if isinstance(seed, np.ndarray):
            seed = seed.tolist()
        obs, seeds, masks = self._v.reset(seed)
        if isinstance(seed, (numbers.Integral, np.integer)) and not isinstance(seed, bool):
            self._np_random = np.random.default_rng(int(seed))
            self._np_random_seed = int(seed)
        self._started = True
        ones = np.ones(self.num_envs, dtype=bool)
        return obs, {"seed": seeds, "_seed": ones, "action_mask": masks, "_action_mask": ones}

    def step(self, actions):
        if not self._started:
            raise RuntimeError("VectorFingerEnv.step() before reset()")
        obs, rewards, terminations, truncations, applied, seeds, masks = self._v.step(np.asarray(actions))
        ones = np.ones(self.num_envs, dtype=bool)
        return obs, rewards, terminations, truncations, {"action_applied": applied, "_action_applied": ones,
                                                         "seed": seeds, "_seed": ones,
                                                         "action_mask": masks, "_action_mask": ones}

    def action_masks(self):
        """Which of the 2N + 2 actions change each environment's controls (n × (2N + 2), int8)."""
        return self._v.action_masks()

    def close(self, **kwargs):
        pass

    def __repr__(self):
        return f"<VectorFingerEnv {self.num_envs} × {self.scenario.goal_name} in {self.world}, {self.threads} threads>"
