"""knuckle.Planner: the closed loop's MCTS as an agent that is asked for one action at a time.

    env = knuckle.FingerEnv("models/pinch.yaml", world="mujoco")
    planner = knuckle.Planner("models/pinch.yaml", world="mujoco")
    obs, info = env.reset(seed=3)
    while True:
        obs, reward, terminated, truncated, info = env.step(planner.act(obs, info))
        if terminated or truncated:
            break

It plans as `knuckle plan` (world "quasi_static") or `knuckle episode` (world "mujoco") does: the
same belief, estimator (belief.estimator, resolved for that loop), MCTS settings and seed, and the
same verdicts; so the loop above gives `knuckle episode --set planner.seed=3`'s costs and steps
exactly. act() reads the controls from the observation and the angles from info["theta_rad"] (the
unrounded reading) when given, else from the observation's degrees. An info with step 0 (a reset's)
starts a new run seeded with info["seed"], so one Planner follows an environment through its resets;
reset(seed) does it by hand. Where the closed loop would end the run instead of acting (the goal is
unreachable, the cut-off, no action), act() raises knuckle.PlannerStopped with the loop's reason.
"""
import os

import numpy as np

from . import _knuckle
from .env import _checked_scenario, _checked_world


class PlannerStopped(RuntimeError):
    """The closed loop would end the run here: `status` ("reached", "cut_off", "unreachable") and
    `reason` are the loop's (as `knuckle episode` prints them)."""

    def __init__(self, status, reason):
        super().__init__(f"Planner.act: the run ends here ({status}){': ' + reason if reason else ''}")
        self.status = status
        self.reason = reason


class Planner:
    """The MCTS of the scenario's closed loop, one action per call (module knuckle.agent)."""

    def __init__(self, scenario, world="quasi_static", overrides=None):
        self.scenario = _checked_scenario(scenario, overrides, "Planner")
        self.world = _checked_world(world, "Planner")
        self._agent = _knuckle._Agent(self.scenario, world)
        self._started = False

    def reset(self, seed=None):
        """A new run: `seed` is planner.seed (None: the scenario's the first time, the next after)."""
        self._agent.reset(seed)
        self._started = True

    def act(self, observation, info=None):
        """The action at `observation` (FingerEnv's: angles in deg, pressures in psi, tension in N)."""
        from . import InputError
        obs = np.asarray(observation, dtype=np.float64)
        n = self.scenario.knuckles
        if obs.shape != (2 * n + 1,):
            raise InputError(f"Planner.act: observation: expected FingerEnv's {2 * n + 1} numbers ({n} angles in deg, "
                             f"{n} pressures in psi, the tension in N), got shape {obs.shape}")
        info = info or {}
        if info.get("step") == 0 or not self._started:
            self.reset(info.get("seed"))
        theta = info.get("theta_rad")
        theta = np.radians(obs[:n]) if theta is None else np.asarray(theta, dtype=np.float64)
        action = self._agent.act(obs[n:2 * n], float(obs[2 * n]), theta)
        if action < 0:
            raise PlannerStopped(self._agent.status, self._agent.reason)
        return action

    @property
    def seed(self):
        return self._agent.seed

    @property
    def estimator(self):
        """The estimator the loop uses: "none", "offset", "fit" or "posterior"."""
        return self._agent.estimator

    @property
    def last_search(self):
        """The last search's figures: action, iterations, nodes, max_depth, seconds, root_value, probe."""
        return self._agent.last_search

    def __repr__(self):
        return f"<knuckle.Planner {self.scenario.goal_name} for {self.world}, estimator {self.estimator}>"
