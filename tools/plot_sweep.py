#!/usr/bin/env python3
"""Draws the PNG plots of a `knuckle sweep` folder (paper Figs. 6-8 and Table I) with matplotlib.

Usage: tools/plot_sweep.py OUT_DIR     (reads OUT_DIR/*.csv, writes OUT_DIR/*.png)
Each PNG is written to a temporary name and renamed, so a failed run leaves no half-written file.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")  # headless
import matplotlib.pyplot as plt  # noqa: E402


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(v):
    return float("nan") if v in ("", "—", "nan") else float(v)


def save(fig, path):
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=120, bbox_inches="tight")
    plt.close(fig)
    os.replace(tmp, path)


def fig6(out):
    if not any(os.path.exists(os.path.join(out, f"fig6_{g}.csv")) for g in ("pinch", "wrap")):
        return
    fig, axes = plt.subplots(1, 2, figsize=(13, 4))
    fig.subplots_adjust(wspace=0.5)
    for ax, grasp, title in zip(axes, ("pinch", "wrap"), ("(a) pinch from (50°, 0°, 0°)", "(b) wrap from (30°, 0°, 0°)")):
        path = os.path.join(out, f"fig6_{grasp}.csv")
        if not os.path.exists(path):
            continue
        r = rows(path)
        step = [int(x["step"]) for x in r]
        for key, label in (("p1_psi", "P1"), ("p2_psi", "P2"), ("p3_psi", "P3")):
            ax.plot(step, [num(x[key]) for x in r], label=f"{label} (psi)")
        ax.set_xlabel("step")
        ax.set_ylabel("pressure (psi)")
        ax2 = ax.twinx()
        ax2.plot(step, [num(x["t_n"]) for x in r], "k--", label="T (N)")
        ax2.set_ylabel("tension (N)")
        ax.set_title(title)
        h1, l1 = ax.get_legend_handles_labels()
        h2, l2 = ax2.get_legend_handles_labels()
        ax.legend(h1 + h2, l1 + l2, loc="upper left", fontsize=8)
    fig.suptitle("Fig. 6: control variables along the path (closed loop in MuJoCo, σ = 0)")
    save(fig, os.path.join(out, "fig6.png"))


def sweep_figure(out, name, xkey, xlabel, title):
    path = os.path.join(out, f"{name}.csv")
    if not os.path.exists(path):
        return
    r = rows(path)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 3.8))
    for grasp, marker in (("pinch", "o"), ("wrap", "s")):
        g = sorted((x for x in r if x["grasp"] == grasp), key=lambda x: num(x[xkey]))
        xs = [num(x[xkey]) for x in g]
        ok = [x for x in g if int(x["reached"]) > 0]
        a1.errorbar([num(x[xkey]) for x in ok], [num(x["cost_positive_work_mean"]) for x in ok],
                    yerr=[num(x["cost_positive_work_sd"]) for x in ok], marker=marker, capsize=3, label=grasp)
        a2.errorbar([num(x[xkey]) for x in ok], [num(x["planning_s_mean"]) for x in ok],
                    yerr=[num(x["planning_s_sd"]) for x in ok], marker=marker, capsize=3, label=grasp)
        bad = [num(x[xkey]) for x in g if int(x["unreachable"]) == int(x["trials"])]
        if bad:
            for a in (a1, a2):
                a.plot(bad, [0] * len(bad), "x", color=a.lines[-1].get_color(), markersize=9,
                       label=f"{grasp}: unreachable")
        del xs
    a1.set_xlabel(xlabel)
    a1.set_ylabel("cost, positive work (N·mm)")
    a2.set_xlabel(xlabel)
    a2.set_ylabel("planning time per trajectory (s)")
    for a in (a1, a2):
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
    fig.suptitle(title)
    save(fig, os.path.join(out, f"{name}.png"))


def table1(out):
    path = os.path.join(out, "table1.csv")
    if not os.path.exists(path):
        return
    r = rows(path)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.5))
    names = [x["grasp"] for x in r]
    xs = range(len(names))
    w = 0.38
    a1.bar([i - w / 2 for i in xs], [num(x["cost_positive_work_mean"]) for x in r], w,
           yerr=[num(x["cost_positive_work_sd"]) for x in r], capsize=3, label="knuckle (MuJoCo closed loop)")
    a1.bar([i + w / 2 for i in xs], [num(x["paper_cost_nmm"]) for x in r], w,
           yerr=[num(x["paper_cost_sd"]) for x in r], capsize=3, label="paper")
    a2.bar([i - w / 2 for i in xs], [num(x["planning_s_mean"]) for x in r], w,
           yerr=[num(x["planning_s_sd"]) for x in r], capsize=3, label="knuckle")
    a2.bar([i + w / 2 for i in xs], [num(x["paper_time_s"]) for x in r], w,
           yerr=[num(x["paper_time_sd"]) for x in r], capsize=3, label="paper")
    a2.set_yscale("log")
    for a, label in ((a1, "cost (N·mm)"), (a2, "planning time (s, log)")):
        a.set_xticks(list(xs))
        a.set_xticklabels(names)
        a.set_ylabel(label)
        a.legend(fontsize=8)
    fig.suptitle("Table I: 10 trials without noise")
    save(fig, os.path.join(out, "table1.png"))


def grasp_test(out):
    path = os.path.join(out, "grasp_test.csv")
    if not os.path.exists(path):
        return
    r = rows(path)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 3.8))
    for grasp, marker in (("pinch", "o"), ("wrap", "s")):
        s = sorted((x for x in r if x["grasp"] == grasp and x["varied"] == "sigma"), key=lambda x: num(x["sigma"]))
        a1.plot([num(x["sigma"]) for x in s], [num(x["hold_rate"]) for x in s], marker=marker, label=grasp)
        z = sorted((x for x in r if x["grasp"] == grasp and x["varied"] == "size"), key=lambda x: num(x["object_radius_mm"]))
        a2.plot([num(x["object_radius_mm"]) for x in z], [num(x["hold_rate"]) for x in z], marker=marker,
                label=f"{grasp} (nominal {'10' if grasp == 'pinch' else '45'} mm)")
    a1.set_xlabel("stiffness error σ (per episode, each knuckle of each finger)")
    a2.set_xlabel("object radius (mm), σ = 0.05")
    for a in (a1, a2):
        a.set_ylabel("hold rate through the lift")
        a.set_ylim(-0.05, 1.05)
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.suptitle("Gripper: does the open-loop quasi-static plan hold the object?")
    save(fig, os.path.join(out, "grasp_test.png"))


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_sweep.py OUT_DIR")
    out = sys.argv[1]
    table1(out)
    fig6(out)
    sweep_figure(out, "fig7", "neutral1_deg", "neutral proximal angle (deg)",
                 "Fig. 7: neutral proximal angle (middle, distal 0°), σ = 0; × = unreachable")
    sweep_figure(out, "fig8", "sigma", "stiffness uncertainty σ", "Fig. 8: uncertainty, neutral (45°, 0°, 0°)")
    grasp_test(out)
    print(f"plots: {', '.join(sorted(f for f in os.listdir(out) if f.endswith('.png')))} in {out}")


if __name__ == "__main__":
    main()
