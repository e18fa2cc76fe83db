#!/usr/bin/env bash
# The main job: install what is missing, build in Release, then for the pinch and the wrap grasp
# run the closed loop (MCTS on Eq. 1 ⇄ MuJoCo), print each summary beside the exact optimum of the
# quasi-static model, and render the episode headless to renders/<grasp>.mp4 and .png; then the
# two-finger gripper grasps its object and lifts it (renders/gripper_<grasp>.mp4 and .png).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh build
mkdir -p out renders
for grasp in pinch wrap; do
  echo "=== $grasp: closed-loop episode in MuJoCo (run folder: out/$grasp)"
  build/knuckle episode "models/$grasp.yaml" --dir "out/$grasp" \
    --video "renders/$grasp.mp4" --still "renders/$grasp.png"
  echo "=== $grasp: exact lattice optimum of the quasi-static model"
  build/knuckle optimal "models/$grasp.yaml" --out "out/${grasp}_optimal.csv"
done
for grasp in pinch wrap; do
  echo "=== gripper $grasp: two fingers, an object, the lift (run folder: out/gripper_$grasp)"
  build/knuckle episode "models/gripper_$grasp.yaml" --dir "out/gripper_$grasp" \
    --video "renders/gripper_$grasp.mp4" --still "renders/gripper_$grasp.png"
done
# One held and one dropped grasp of the same draw (σ = 0.10 per episode, seed 2): the closed loop
# on angles and touch holds the ball; today's open-loop plan stops short of it and drops it.
echo "=== gripper pinch at sigma 0.10, seed 2: closed loop (held) and open loop (dropped)"
build/knuckle episode models/gripper_pinch.yaml --sigma 0.1 --seed 2 --dir out/gripper_pinch_held \
  --video renders/gripper_pinch_held.mp4 --still renders/gripper_pinch_held.png
build/knuckle episode models/gripper_pinch.yaml --sigma 0.1 --seed 2 --set gripper.control=open_loop \
  --dir out/gripper_pinch_dropped --video renders/gripper_pinch_dropped.mp4 --still renders/gripper_pinch_dropped.png
echo
echo "videos: $(pwd)/renders/{pinch,wrap,gripper_pinch,gripper_wrap,gripper_pinch_held,gripper_pinch_dropped}.mp4"
echo "stills: $(pwd)/renders/{pinch,wrap,gripper_pinch,gripper_wrap,gripper_pinch_held,gripper_pinch_dropped}.png"
