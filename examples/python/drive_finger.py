#!/usr/bin/python3
"""Drive the finger from Python: plan a pinch with knuckle's MCTS on Eq. 1, replay the plan's
actions in the MuJoCo world through the Gymnasium-style environment, and compare the costs.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/drive_finger.py models/pinch.yaml [frame.png]
"""
import sys

import numpy as np

import knuckle


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else "models/pinch.yaml"
    scenario = knuckle.load_scenario(path, {"planner.iterations": 100})

    plan = knuckle.plan(scenario)  # the quasi-static world, as `knuckle plan`
    print(f"planned on Eq. 1: {plan.status}, {plan.steps} steps, "
          f"{plan.cost_positive_work_nmm:.2f} N mm positive work, {plan.planning_s:.3f} s planning")

    # The same actions, open loop, in MuJoCo (gravity on: the plant sags below Eq. 1's angles).
    env = knuckle.FingerEnv(scenario, world="mujoco", render_mode="rgb_array", render_size=(320, 240))
    obs, info = env.reset(seed=scenario.seed)
    total = 0.0
    terminated = False
    for action in plan.trace["action"][1:].astype(int):
        if terminated:  # MuJoCo passed the goal test before the plan's last step
            break
        obs, reward, terminated, truncated, info = env.step(action)
        total -= reward
    error = obs[:3] - plan.trace["theta_deg"][-1]
    print(f"replayed in MuJoCo: {total:.2f} N mm positive work, goal test {'passed' if terminated else 'failed'}, "
          f"final angles off Eq. 1's by {np.array2string(error, precision=2)} deg")

    if len(sys.argv) > 2:  # the last frame as a PNG, with matplotlib (python3-matplotlib)
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        plt.imsave(sys.argv[2], env.render())
        print(f"wrote {sys.argv[2]}")


if __name__ == "__main__":
    main()
