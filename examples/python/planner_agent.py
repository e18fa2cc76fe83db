#!/usr/bin/python3
"""The MCTS as an agent beside a random one, in the same Gymnasium loop: both step the registered
environment, one action per call, and are charged the same cost (minus the reward).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/planner_agent.py [knuckle/FingerPinchMujoco-v0]
"""
import sys

import knuckle


def run(env, act, seed):
    obs, info = env.reset(seed=seed)
    cost = 0.0
    while True:
        obs, reward, terminated, truncated, info = env.step(act(obs, info))
        cost -= reward
        if terminated or truncated:
            return cost, info["step"], terminated


def main():
    env_id = sys.argv[1] if len(sys.argv) > 1 else "knuckle/FingerPinch-v0"
    env = knuckle.make(env_id, overrides={"planner.iterations": 200})
    planner = knuckle.Planner(env.scenario, world=env.world)
    env.action_space.seed(0)
    random_agent = lambda obs, info: env.action_space.sample(mask=info["action_mask"])  # noqa: E731
    for name, act in (("MCTS (knuckle.Planner)", planner.act), ("random (masked)", random_agent)):
        cost, steps, reached = run(env, act, seed=1)
        print(f"{name:<24} {'reached' if reached else 'not reached':<12} {steps:4d} steps "
              f"{cost:9.2f} N mm positive work")


if __name__ == "__main__":
    main()
