#!/usr/bin/env python3
"""Draws the PNG plots of a `knuckle sweep` folder (paper Figs. 4, 6-8, Table I, the noise rows) with matplotlib.

Usage: tools/plot_sweep.py OUT_DIR     (reads OUT_DIR/*.csv, writes OUT_DIR/*.png)
Each PNG is written to a temporary name and renamed, so a failed run leaves no half-written file.
A missing CSV skips its figure; a missing optional column (cost_eq2_sd, trials.csv's world) is
read as absent (no error bar; the world is MuJoCo).

Conventions, as the paper's: every cost plot shows both metrics, "positive work" and "Eq. 2 as
printed"; σ is in percent of the ideal stiffness; a point no trial reached is marked in a thin
"unreachable" strip under the axes, never at a cost value; a point some trials reached says how
many (e.g. 7/10); legends sit below the axes, clear of the data.
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")  # headless
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

GRASPS = (("pinch", "o", "C0"), ("wrap", "s", "C1"))
WORLD_TEXT = {"mujoco": "closed loop in MuJoCo", "quasi_static": "quasi-static Eq. 1 world"}
PW = "positive work"
EQ2 = "Eq. 2 as printed"


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(v):
    """A CSV cell as a float; empty, '—', 'nan' or a missing column (None) read as NaN."""
    if v is None:
        return float("nan")
    v = v.strip()
    if v in ("", "—", "-", "nan", "NaN"):
        return float("nan")
    return float(v)


def count(v):
    x = num(v)
    return 0 if math.isnan(x) else int(round(x))


def sd(v):
    """An SD cell for an error bar: NaN (no bar, no flat cap across the marker) where it is 0 or absent."""
    x = num(v)
    return float("nan") if x == 0 else x


def err(values):
    """yerr for errorbar/bar: None where no value is finite (matplotlib 3.6 fails on an all-NaN yerr)."""
    if values is None or not any(math.isfinite(v) for v in values):
        return None
    return values


def save(fig, path):
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=120, bbox_inches="tight")
    plt.close(fig)
    os.replace(tmp, path)


def world_text(out, experiment=None):
    """Which world the closed-loop runs were in, from trials.csv's `world` column (default MuJoCo).

    The rows of `experiment` decide where there are any, else all rows; several worlds are joined."""
    path = os.path.join(out, "trials.csv")
    if not os.path.exists(path):
        return WORLD_TEXT["mujoco"]
    r = rows(path)
    if not r or "world" not in r[0]:
        return WORLD_TEXT["mujoco"]
    mine = [x for x in r if experiment is not None and x.get("experiment") == experiment] or r
    worlds = sorted({(x.get("world") or "mujoco").strip() or "mujoco" for x in mine})
    return " and ".join(WORLD_TEXT.get(w, w) for w in worlds)


def legend_below(fig, axes, handles, labels=None, ncol=2, pad=0.012):
    """A legend under `axes` (below their tick labels and x labels), centred on them, in figure space."""
    if labels is None:
        labels = [h.get_label() for h in handles]
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    inv = fig.transFigure.inverted()
    y0 = min(inv.transform((0, a.get_tightbbox(renderer).y0))[1] for a in axes)
    x0 = min(a.get_position().x0 for a in axes)
    x1 = max(a.get_position().x1 for a in axes)
    fig.legend(handles, labels, loc="upper center", bbox_to_anchor=((x0 + x1) / 2, y0 - pad),
               bbox_transform=fig.transFigure, ncol=ncol, fontsize=8, frameon=False)


def note_below(fig, text, pad=0.015):
    """A line of small text under everything drawn so far (legends included)."""
    fig.canvas.draw()
    y0 = fig.get_tightbbox(fig.canvas.get_renderer()).y0 / fig.get_figheight()
    fig.text(0.5, y0 - pad, text, ha="center", va="top", fontsize=8, color="0.25")


def fig4(out):
    path = os.path.join(out, "fig4.csv")
    if not os.path.exists(path):
        return
    r = rows(path)
    sigmas = sorted({num(x["sigma"]) for x in r if not math.isnan(num(x["sigma"]))})
    if not sigmas:
        return
    fig, axes = plt.subplots(1, len(sigmas), figsize=(5.2 * len(sigmas), 3.8), sharey=True, squeeze=False)
    axes = axes[0]
    fig.subplots_adjust(wspace=0.08, top=0.86)
    handles = []
    for i, (ax, s) in enumerate(zip(axes, sigmas)):
        g = sorted((x for x in r if num(x["sigma"]) == s), key=lambda x: num(x["pressure_psi"]))
        p = [num(x["pressure_psi"]) for x in g]
        k = [num(x["k_ideal_nmm_per_rad"]) for x in g]
        b2 = ax.fill_between(p, [num(x["k_minus_2sd"]) for x in g], [num(x["k_plus_2sd"]) for x in g],
                             color="C0", alpha=0.18, linewidth=0, label="±2σ")
        b1 = ax.fill_between(p, [num(x["k_minus_1sd"]) for x in g], [num(x["k_plus_1sd"]) for x in g],
                             color="C0", alpha=0.38, linewidth=0, label="±1σ")
        (line,) = ax.plot(p, k, "k-", linewidth=1.8, label=ideal_label(p, k))
        ax.set_title(f"({'abcdefgh'[i % 8]}) σ = {s * 100:g} % of ideal stiffness", fontsize=10)
        ax.set_xlabel("knuckle pressure P (psi)")
        ax.grid(alpha=0.3)
        if i == 0:
            ax.set_ylabel("joint stiffness K (N·mm/rad)")
            handles = [line, b1, b2]
    fig.suptitle("Fig. 4: ideal stiffness map K = K0 (1 + α P) and its Gaussian error band")
    legend_below(fig, list(axes), handles, ncol=3)
    save(fig, os.path.join(out, "fig4.png"))


def ideal_label(p, k):
    """'ideal K(P) = K0 (1 + α P)' with the numbers where the map is that line, else 'ideal K(P)'."""
    pts = [(a, b) for a, b in zip(p, k) if not (math.isnan(a) or math.isnan(b))]
    if len(pts) >= 2 and pts[0][0] == 0 and pts[-1][0] > 0 and pts[0][1] > 0:
        k0 = pts[0][1]
        alpha = (pts[-1][1] / k0 - 1) / pts[-1][0]
        if all(abs(b - k0 * (1 + alpha * a)) <= 1e-3 * max(1.0, abs(b)) for a, b in pts):
            return f"ideal K(P) = {k0:.4g} (1 + {alpha:.3g} P)"
    return "ideal K(P)"


def fig6(out):
    if not any(os.path.exists(os.path.join(out, f"fig6_{g}.csv")) for g in ("pinch", "wrap")):
        return
    fig, axes = plt.subplots(1, 2, figsize=(13, 4))
    fig.subplots_adjust(wspace=0.5, top=0.86)
    drawn = []
    for ax, grasp, title in zip(axes, ("pinch", "wrap"), ("(a) pinch from (50°, 0°, 0°)", "(b) wrap from (30°, 0°, 0°)")):
        path = os.path.join(out, f"fig6_{grasp}.csv")
        if not os.path.exists(path):
            ax.set_axis_off()
            continue
        r = rows(path)
        step = [int(x["step"]) for x in r]
        for key, label in (("p1_psi", "P1"), ("p2_psi", "P2"), ("p3_psi", "P3")):
            ax.plot(step, [num(x[key]) for x in r], label=f"{label} (psi, left axis)")
        ax.set_xlabel("step")
        ax.set_ylabel("pressure (psi)")
        ax.grid(alpha=0.3)
        ax2 = ax.twinx()
        ax2.plot(step, [num(x["t_n"]) for x in r], "k--", label="T (N, right axis)")
        ax2.set_ylabel("tension (N)")
        ax.set_title(title)
        h1, l1 = ax.get_legend_handles_labels()
        h2, l2 = ax2.get_legend_handles_labels()
        drawn.append((ax, ax2, h1 + h2, l1 + l2))
    fig.suptitle(f"Fig. 6: control variables along the path ({world_text(out)}, σ = 0)")
    for ax, ax2, h, lab in drawn:
        legend_below(fig, [ax, ax2], h, lab, ncol=2)
    save(fig, os.path.join(out, "fig6.png"))


def columns(groups):
    """Legend handles laid out so that each group fills one column (matplotlib fills column by column)."""
    n = max((len(g) for g in groups), default=0)
    blank = Line2D([], [], linestyle="none", marker="none", label="")
    return [h for g in groups for h in g + [blank] * (n - len(g))]


def sweep_figure(out, name, xkey, xlabel, title, xscale=1.0):
    """Fig. 7 / Fig. 8: cost (both metrics) and planning time against `xkey` (times `xscale`), pinch and
    wrap; each panel has an 'unreachable' strip below it for the points no trial reached."""
    path = os.path.join(out, f"{name}.csv")
    if not os.path.exists(path):
        return
    r = rows(path)
    has_eq2_sd = bool(r) and "cost_eq2_sd" in r[0]
    fig = plt.figure(figsize=(12, 4.6))
    gs = fig.add_gridspec(2, 2, height_ratios=[6, 1], hspace=0.06, wspace=0.24)
    a1 = fig.add_subplot(gs[0, 0])
    a2 = fig.add_subplot(gs[0, 1])
    s1 = fig.add_subplot(gs[1, 0], sharex=a1)
    s2 = fig.add_subplot(gs[1, 1], sharex=a2)
    nrow = len(GRASPS)
    strip_y = {g: 1 - (i + 1) / (nrow + 1) for i, (g, _, _) in enumerate(GRASPS)}
    cost_by, time_by = [], []  # per grasp: its legend entries (one legend column per grasp)
    any_partial = False
    for grasp, marker, color in GRASPS:
        g = sorted((x for x in r if x["grasp"] == grasp), key=lambda x: num(x[xkey]))
        if not g:
            continue
        cost_h, time_h = [], []
        cost_by.append(cost_h)
        time_by.append(time_h)
        ok = [x for x in g if count(x["reached"]) > 0]
        xs = [num(x[xkey]) * xscale for x in ok]
        pw = a1.errorbar(xs, [num(x["cost_positive_work_mean"]) for x in ok],
                         yerr=err([sd(x["cost_positive_work_sd"]) for x in ok]), marker=marker, color=color,
                         linestyle="-", capsize=3, label=f"{grasp}: {PW}")
        eq2_sd = [sd(x.get("cost_eq2_sd")) for x in ok] if has_eq2_sd else None
        eq = a1.errorbar(xs, [num(x["cost_eq2_mean"]) for x in ok], yerr=err(eq2_sd), marker=marker, color=color,
                         linestyle="--", markerfacecolor="white", capsize=5, elinewidth=0.9, alpha=0.9,
                         label=f"{grasp}: {EQ2}")
        tm = a2.errorbar(xs, [num(x["planning_s_mean"]) for x in ok],
                         yerr=err([sd(x["planning_s_sd"]) for x in ok]), marker=marker, color=color,
                         capsize=3, label=grasp)
        cost_h += [pw, eq]
        time_h.append(tm)
        # some but not all trials reached: say how many, at the point (cost and time panels)
        for x in ok:
            if count(x["reached"]) < count(x["trials"]):
                any_partial = True
                frac = f"{count(x['reached'])}/{count(x['trials'])}"
                xv = num(x[xkey]) * xscale
                for ax, key in ((a1, "cost_positive_work_mean"), (a2, "planning_s_mean")):
                    yv = num(x[key])
                    if not math.isnan(yv):
                        ax.annotate(frac, (xv, yv), xytext=(5, 6), textcoords="offset points",
                                    fontsize=7, color=color,
                                    bbox=dict(boxstyle="round,pad=0.15", fc="white", ec=color, lw=0.6))
        # no trial reached: a cross in the strip, never at a cost value
        bad = [num(x[xkey]) * xscale for x in g if count(x["reached"]) == 0]
        for s, h in ((s1, cost_h), (s2, time_h)):
            if bad:
                (u,) = s.plot(bad, [strip_y[grasp]] * len(bad), "x", color=color, markersize=8,
                              markeredgewidth=2, linestyle="none",
                              label=f"{grasp}: unreachable (0/{count(g[0]['trials'])} reached)")
                h.append(u)
    for s in (s1, s2):
        s.set_ylim(0, 1)
        s.set_yticks([])
        s.set_facecolor("0.94")
        s.set_ylabel("unreachable", rotation=0, ha="right", va="center", fontsize=8)
        s.grid(axis="x", alpha=0.3)
        s.set_xlabel(xlabel)
    for a in (a1, a2):
        a.tick_params(labelbottom=False)
        a.grid(alpha=0.3)
    a1.set_ylabel("cost (N·mm)")
    a1.set_title(f"cost: {PW} (solid), {EQ2} (dashed{'' if has_eq2_sd else ', no SD in the CSV'})",
                 fontsize=10)
    a2.set_ylabel("planning time per trajectory (s)")
    a2.set_title("planning time", fontsize=10)
    fig.suptitle(title)
    legend_below(fig, [a1, s1], columns(cost_by), ncol=max(1, len(cost_by)))
    legend_below(fig, [a2, s2], columns(time_by), ncol=max(1, len(time_by)))
    if any_partial:
        note_below(fig, "n/N beside a point: only n of its N trials reached the goal (mean and SD over those n)")
    save(fig, os.path.join(out, f"{name}.png"))


def table1(out):
    path = os.path.join(out, "table1.csv")
    if not os.path.exists(path):
        return
    r = rows(path)
    world = world_text(out, "table1")
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 3.8))
    fig.subplots_adjust(wspace=0.28)
    names = [x["grasp"] for x in r]
    xs = list(range(len(names)))
    w = 0.27
    paper_label = "paper (Eq. 2 as printed, its Table I)"
    series = (
        (-w, "cost_positive_work_mean", "cost_positive_work_sd", f"knuckle: {PW}", "C0", None),
        (0.0, "cost_eq2_mean", "cost_eq2_sd", f"knuckle: {EQ2}", "C0", "//"),
        (w, "paper_cost_nmm", "paper_cost_sd", paper_label, "0.55", None),
    )
    for dx, mk, sk, label, color, hatch in series:
        vals = [num(x.get(mk)) for x in r]
        sds = [sd(x.get(sk)) for x in r]
        bars = a1.bar([i + dx for i in xs], vals, w, yerr=err(sds), capsize=3, label=label, color=color,
                      hatch=hatch, edgecolor="white" if hatch is None else "C0",
                      alpha=0.55 if hatch else 1.0)
        for b, v, s in zip(bars, vals, sds):
            if not math.isnan(v):
                a1.annotate(f"{v:.0f}", (b.get_x() + b.get_width() / 2, v + (0 if math.isnan(s) else s)),
                            xytext=(0, 2), textcoords="offset points", ha="center", va="bottom", fontsize=7)
    w2 = 0.38
    a2.bar([i - w2 / 2 for i in xs], [num(x["planning_s_mean"]) for x in r], w2,
           yerr=err([num(x["planning_s_sd"]) for x in r]), capsize=3, label=f"knuckle ({world})", color="C0")
    a2.bar([i + w2 / 2 for i in xs], [num(x["paper_time_s"]) for x in r], w2,
           yerr=err([num(x["paper_time_sd"]) for x in r]), capsize=3, label="paper (its Table I)", color="0.55")
    a2.set_yscale("log")
    for a, label in ((a1, "cost (N·mm)"), (a2, "planning time per trajectory (s, log)")):
        a.set_xticks(xs)
        a.set_xticklabels(names)
        a.set_ylabel(label)
        a.grid(axis="y", alpha=0.3)
    a1.margins(y=0.12)
    a1.set_title(f"cost (knuckle: {world})", fontsize=10)
    a2.set_title("planning time", fontsize=10)
    trials = sorted({count(x.get("trials")) for x in r})
    n = "/".join(str(t) for t in trials) if trials else "10"
    fig.suptitle(f"Table I: {n} trials without noise")
    h1, l1 = a1.get_legend_handles_labels()
    h2, l2 = a2.get_legend_handles_labels()
    legend_below(fig, [a1], h1, l1, ncol=1)
    legend_below(fig, [a2], h2, l2, ncol=1)
    save(fig, os.path.join(out, "table1.png"))


def grasp_test(out):
    path = os.path.join(out, "grasp_test.csv")
    if not os.path.exists(path):
        return
    r = rows(path)
    fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(15, 3.9))
    fig.subplots_adjust(wspace=0.28)
    objects = (("ball", "o", "tab:blue"), ("can", "s", "tab:orange"), ("box", "^", "tab:green"))
    for obj, marker, color in objects:
        for control, style in (("closed_loop", "-"), ("closed_loop_offset_filter", "--"), ("open_loop", ":")):
            s = sorted((x for x in r if x["object"] == obj and x["varied"] == "sigma" and x["control"] == control),
                       key=lambda x: num(x["sigma"]))
            if s:
                a1.plot([num(x["sigma"]) * 100 for x in s], [num(x["hold_rate"]) for x in s], marker=marker,
                        linestyle=style, color=color, label=f"{obj}, {control.replace('_', ' ')}")
        z = sorted((x for x in r if x["object"] == obj and x["varied"] == "size"), key=lambda x: num(x["object_radius_mm"]))
        if z:
            a2.plot([num(x["object_radius_mm"]) for x in z], [num(x["hold_rate"]) for x in z], marker=marker,
                    color=color, label=obj)
        f = sorted((x for x in r if x["object"] == obj and x["varied"] in ("offset", "sigma") and x["control"] == "closed_loop"
                    and (x["varied"] == "offset" or abs(num(x["sigma"]) - 0.05) < 1e-9)),
                   key=lambda x: num(x["object_offset_mm"]))
        if f:
            a3.plot([num(x["object_offset_mm"]) for x in f], [num(x["hold_rate"]) for x in f], marker=marker,
                    color=color, label=obj)
    a1.set_xlabel("stiffness error σ (% of ideal stiffness)\ndrawn per episode, each knuckle of each finger")
    a2.set_xlabel("object radius or half-width (mm)\nclosed loop, σ = 5 %")
    a3.set_xlabel("object offset from the centre line (mm)\nclosed loop, σ = 5 %")
    for a in (a1, a2, a3):
        a.set_ylabel("hold rate through the lift")
        a.set_ylim(-0.05, 1.05)
        a.grid(alpha=0.3)
    fig.suptitle("Gripper: does the grasp hold the object? (closed loop on angles and touch vs the open-loop plan)")
    for a, n in ((a1, 3), (a2, 1), (a3, 1)):
        h, lab = a.get_legend_handles_labels()
        legend_below(fig, [a], h, lab, ncol=n)
    save(fig, os.path.join(out, "grasp_test.png"))


def noise(out):
    """noise.png: each noise row's cost as a ratio to its exact reference, per mode of the error."""
    path = os.path.join(out, "noise.csv")
    if not os.path.exists(path):
        return
    r = rows(path)
    world = world_text(out, "noise")
    modes = (("per_action", "stiffness error drawn per action", "lattice MDP's policy", 1.05),
             ("per_episode", "stiffness error drawn per episode", "oracle of the draw", 1.10))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), sharey=True)
    fig.subplots_adjust(wspace=0.08, top=0.82)
    any_partial = False
    for ax, (mode, title, ref, target) in zip(axes, modes):
        partial = []  # rows where the planner or its reference did not always reach: listed in a box
        for grasp, marker, color in GRASPS:
            for gravity, style in (("on", "-"), ("off", "--")):
                g = sorted((x for x in r if x["grasp"] == grasp and x["noise"] == mode and x["gravity"] == gravity),
                           key=lambda x: num(x["sigma"]))
                if not g:
                    continue
                xs = [num(x["sigma"]) * 100 for x in g]
                ys = [num(x["ratio_to_reference"]) for x in g]
                ax.plot(xs, ys, marker=marker, linestyle=style, color=color, label=f"{grasp}, gravity {gravity}")
                for x, row in zip(xs, g):
                    n, k, kr = count(row["trials"]), count(row["reached"]), count(row["reference_reached"])
                    if k < n or kr < n:
                        partial.append(f"{grasp}, gravity {gravity}, σ {x:g} %: {k}/{n} (ref. {kr}/{n})")
        if partial:
            any_partial = True
            ax.text(0.02, 0.98, "reached:\n" + "\n".join(partial), transform=ax.transAxes, ha="left", va="top",
                    fontsize=7, color="0.25", bbox=dict(facecolor="white", edgecolor="0.8", alpha=0.9))
        ax.set_xlim(2, 23)
        ax.set_xticks([5, 10, 15, 20])
        ax.axhline(1.0, color="0.3", linewidth=0.8)
        ax.axhline(target, color="0.5", linewidth=0.8, linestyle=":")
        ax.annotate(f"target at σ ≤ 10 %: {target:.2f}", (2, target), xytext=(2, 2),
                    textcoords="offset points", fontsize=7, color="0.4")
        ax.set_title(f"{title}\nreference: the {ref}", fontsize=10)
        ax.set_xlabel("stiffness uncertainty σ (% of ideal stiffness)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("mean cost / reference's (trials both reached)")
    fig.suptitle(f"Planning under uncertainty against exact references; {world}")
    h, lab = axes[0].get_legend_handles_labels()
    h2, lab2 = axes[1].get_legend_handles_labels()
    for hh, ll in zip(h2, lab2):
        if ll not in lab:
            h.append(hh)
            lab.append(ll)
    legend_below(fig, list(axes), h, lab, ncol=max(1, len(lab)))
    if any_partial:
        note_below(fig, "n/N (ref. m/N): the planner reached the goal in n of N trials, its reference in m; "
                        "the ratio is over the trials both reached")
    save(fig, os.path.join(out, "noise.png"))


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_sweep.py OUT_DIR")
    out = sys.argv[1]
    table1(out)
    fig4(out)
    fig6(out)
    sweep_figure(out, "fig7", "neutral1_deg", "neutral proximal angle (deg)",
                 f"Fig. 7: neutral proximal angle (middle, distal 0°), σ = 0; {world_text(out, 'fig7')}")
    sweep_figure(out, "fig8", "sigma", "stiffness uncertainty σ (% of ideal stiffness)",
                 f"Fig. 8: stiffness uncertainty, neutral (45°, 0°, 0°); {world_text(out, 'fig8')}",
                 xscale=100.0)
    noise(out)
    grasp_test(out)
    print(f"plots: {', '.join(sorted(f for f in os.listdir(out) if f.endswith('.png')))} in {out}")


if __name__ == "__main__":
    main()
