#!/usr/bin/env python3
"""Draws the PNG plots of a `knuckle design` folder (docs/design.md) with matplotlib.

Usage: tools/plot_design.py DIR     (reads DIR/designs.csv and DIR/best_plan.csv, writes DIR/*.png)

- pareto.png: the feasible designs' energy against their robustness (or, in a study without
  robustness draws, the worst goal's energy), the Pareto front joined, the best design marked;
- partial_dependence.png: the energy against each design variable that varies, with the mean and
  the share feasible per bin and the infeasible designs in a thin strip under the axes;
- best_controls.png (only when best_plan.csv is there): the best design's and the base's pressures,
  tension and joint angles along each goal's path (the paper's Fig. 6).

Every input is read and checked before anything is drawn: a missing designs.csv, a missing column
or a cell that is not a number where one is needed is named on stderr (the file, the row as an
editor counts it with the header as row 1, and the column) and the script exits 1 writing no PNG.
Each PNG is written to a temporary name and renamed, so a failed run leaves no half-written file.

Conventions, as tools/plot_sweep.py's: energies are N·mm of positive work (the exact optimum's,
weighted over the goals); a design with no figure for an axis (infeasible: a goal unreachable or no
valid finger; no robustness draw reaching) is marked in a thin strip under the axes, never at a
value; legends sit below the axes, clear of the data.
"""
import csv
import math
import os
import re
import sys

# matplotlib is imported by import_matplotlib() once every input is checked, so a malformed input is
# reported without matplotlib's start-up; these names are set there.
plt = None
Line2D = None

HEAD = ("design", "phase", "hash")
FIGURES = ("feasible", "energy_nmm", "worst_energy_nmm", "robust_nmm", "draws_reached", "pareto")
GOAL_FIELDS = ("reached", "miss_deg", "energy_nmm", "steps", "oracle_reached", "oracle_mean_nmm", "oracle_sd_nmm")
# Per goal column: whether it may be empty ("not applicable") and whether it is a whole number.
GOAL_CELLS = {"reached": (False, True), "miss_deg": (True, False), "energy_nmm": (True, False), "steps": (True, True),
              "oracle_reached": (False, True), "oracle_mean_nmm": (True, False), "oracle_sd_nmm": (True, False)}
PHASE_TEXT = {"grid": "grid", "lhs": "Latin hypercube", "global": "optimiser: global pass", "local": "optimiser: local pass",
              "nlopt": "optimiser"}
PHASE_MARKER = {"grid": "s", "lhs": "o", "global": "^", "local": "v"}
PHASE_COLOR = {"grid": "C0", "lhs": "C1", "global": "C2", "local": "C3"}
OPTIMISER_PHASES = ("global", "local")
SPARE_MARKERS = ("D", "P", "X", "h", "*", "p")
MAX_KNUCKLES = 6
DISTINCT_AS_BINS = 8  # at most this many distinct values: each value is its own bin
EQUAL_BINS = 10
ENERGY_TEXT = "the exact optimum's positive work, weighted over the goals"
# Units read from a variable's name, longest suffix first.
UNITS = (("_nmm_per_rad", "N·mm/rad"), ("_per_psi", "1/psi"), ("_nmm", "N·mm"), ("_deg", "deg"), ("_rad", "rad"),
         ("_mm", "mm"), ("_psi", "psi"), ("_n", "N"), ("_s", "s"))


class InputError(Exception):
    """A malformed input: the message names the file, and the row and column where there is one."""


class Design:
    """One row of designs.csv; energy, worst and robust are None where the cell is empty (or the design infeasible)."""
    __slots__ = ("number", "phase", "values", "feasible", "energy", "worst", "robust", "draws", "pareto", "invalid",
                 "oracle_reached")


def read_table(path):
    """(header, [(row number, cells)]) of a CSV; blank lines are skipped; every row has the header's width."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            rows = [(reader.line_num, r) for r in reader if r]
    except FileNotFoundError:
        raise InputError(f"{path}: no such file")
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise InputError(f"{path}: cannot be read as CSV: {e}")
    if not header:
        raise InputError(f"{path}: empty; expected a header row")
    header = [h.strip() for h in header]
    seen = set()
    for h in header:
        if h in seen:
            raise InputError(f"{path}: column {h} appears twice in the header")
        seen.add(h)
    for line, r in rows:
        if len(r) != len(header):
            raise InputError(f"{path}: row {line}: {len(r)} cells; expected {len(header)}, one per column of the header")
    return header, rows


def number(path, line, column, cell, empty_ok=False, whole=False, why=""):
    """A cell as a float (None where it is empty and may be); anything else not a finite number is an error.
    `why` says, where it is empty, why a number is needed there."""
    v = cell.strip()
    if v == "":
        if empty_ok:
            return None
        raise InputError(f"{path}: row {line}, column {column}: empty; expected a number{why}")
    try:
        x = float(v)
    except ValueError:
        x = float("nan")
    if not math.isfinite(x) or (whole and x != int(x)):
        raise InputError(f"{path}: row {line}, column {column}: expected {'a whole number' if whole else 'a number'}, got '{v}'")
    return x


def flag(path, line, column, cell):
    v = cell.strip()
    if v not in ("0", "1"):
        raise InputError(f"{path}: row {line}, column {column}: expected 0 or 1, got '{v}'")
    return v == "1"


def design_columns(path, header):
    """(variables, goals) from designs.csv's header, which must be design,phase,hash,<variables>,feasible,...,pareto,
    per goal G its seven G_* columns, invalid."""
    for name in HEAD + FIGURES + ("invalid",):
        if name not in header:
            raise InputError(f"{path}: no column {name}; expected {','.join(HEAD)},<variables>,{','.join(FIGURES)},"
                             "<per goal G: G_reached ... G_oracle_sd_nmm>,invalid")
    for i, name in enumerate(HEAD):
        if header[i] != name:
            raise InputError(f"{path}: column {i + 1} is {header[i]}; expected {name} (the columns start {','.join(HEAD)})")
    f = header.index("feasible")
    for k, name in enumerate(FIGURES):
        if f + k >= len(header) or header[f + k] != name:
            raise InputError(f"{path}: column {name} is out of place; expected {','.join(FIGURES)} in that order "
                             "after the variables")
    if header[-1] != "invalid":
        raise InputError(f"{path}: the last column is {header[-1]}; expected invalid")
    variables = header[len(HEAD):f]
    rest = header[f + len(FIGURES):-1]
    goals = []
    i = 0
    while i < len(rest):
        if not rest[i].endswith("_reached") or rest[i] == "_reached":
            raise InputError(f"{path}: column {rest[i]}: expected a goal's first column, G_reached, after "
                             f"{'pareto' if i == 0 else rest[i - 1]}")
        g = rest[i][:-len("_reached")]
        for k, field in enumerate(GOAL_FIELDS):
            want = f"{g}_{field}"
            if i + k >= len(rest) or rest[i + k] != want:
                raise InputError(f"{path}: no column {want} (goal {g}); expected its columns "
                                 f"{','.join(g + '_' + x for x in GOAL_FIELDS)} together")
        goals.append(g)
        i += len(GOAL_FIELDS)
    return variables, goals


def read_designs(path):
    header, rows = read_table(path)
    variables, goals = design_columns(path, header)
    designs = []
    for line, r in rows:
        cell = dict(zip(header, r)).__getitem__
        d = Design()
        d.number = int(number(path, line, "design", cell("design"), whole=True))
        d.phase = cell("phase").strip()
        if not d.phase:
            raise InputError(f"{path}: row {line}, column phase: empty; expected grid, lhs, global or local")
        # Empty: a variable this design's finger does not have (a knuckle beyond its count).
        d.values = [number(path, line, v, cell(v), empty_ok=True) for v in variables]
        d.feasible = flag(path, line, "feasible", cell("feasible"))
        d.pareto = flag(path, line, "pareto", cell("pareto"))
        # An infeasible design has no energy: its cells may be empty, and a figure there is not plotted.
        no_energy = not d.feasible
        why = " (the design is feasible)"
        d.energy = number(path, line, "energy_nmm", cell("energy_nmm"), empty_ok=no_energy, why=why)
        d.worst = number(path, line, "worst_energy_nmm", cell("worst_energy_nmm"), empty_ok=no_energy, why=why)
        d.robust = number(path, line, "robust_nmm", cell("robust_nmm"), empty_ok=True)
        d.draws = number(path, line, "draws_reached", cell("draws_reached"))
        if not d.feasible:
            d.energy = d.worst = d.robust = None
        d.oracle_reached = 0  # the most draws reaching any goal: 0 for every design in a study without draws
        for g in goals:
            for field in GOAL_FIELDS:
                empty_ok, whole = GOAL_CELLS[field]
                name = f"{g}_{field}"
                if field == "reached":
                    flag(path, line, name, cell(name))
                else:
                    x = number(path, line, name, cell(name), empty_ok=empty_ok, whole=whole)
                    if field == "oracle_reached":
                        d.oracle_reached = max(d.oracle_reached, int(x))
        d.invalid = cell("invalid").strip()
        designs.append(d)
    return variables, goals, designs


def read_plan(path):
    """best_plan.csv as {(design, goal): [rows sorted by step]} with its knuckle count and goals in file order."""
    header, rows = read_table(path)
    knuckles = sorted(int(m.group(1)) for m in (re.fullmatch(r"p(\d+)_psi", h) for h in header) if m)
    if not knuckles:
        raise InputError(f"{path}: no column p1_psi; expected design,goal,step,action,p1_psi,...,pN_psi,t_n,"
                         "theta1_deg,...,thetaN_deg,work_nmm")
    n = knuckles[-1]
    if not 1 <= n <= MAX_KNUCKLES:
        raise InputError(f"{path}: column p{n}_psi: expected 1 to {MAX_KNUCKLES} knuckles")
    pressures = [f"p{j}_psi" for j in range(1, n + 1)]
    angles = [f"theta{j}_deg" for j in range(1, n + 1)]
    for name in ("design", "goal", "step", "action", *pressures, "t_n", *angles, "work_nmm"):
        if name not in header:
            raise InputError(f"{path}: no column {name} (a finger of {n} knuckles: p1_psi ... p{n}_psi, "
                             f"theta1_deg ... theta{n}_deg)")
    at = {h: i for i, h in enumerate(header)}
    plans, goals = {}, []
    for line, r in rows:
        who = r[at["design"]].strip()
        if who not in ("best", "base"):
            raise InputError(f"{path}: row {line}, column design: expected best or base, got '{who}'")
        goal = r[at["goal"]].strip()
        if not goal:
            raise InputError(f"{path}: row {line}, column goal: empty; expected a goal's name")
        step = number(path, line, "step", r[at["step"]], whole=True)
        if step < 0:
            raise InputError(f"{path}: row {line}, column step: expected a step ≥ 0, got '{r[at['step']].strip()}'")
        number(path, line, "action", r[at["action"]], whole=True)
        # A study over knuckle counts has columns for its most knuckles; a finger of fewer leaves
        # its last pressure and angle columns empty (the same number of each).
        k = n
        while k > 1 and not r[at[pressures[k - 1]]].strip() and not r[at[angles[k - 1]]].strip():
            k -= 1
        for c in pressures[k:] + angles[k:]:
            if r[at[c]].strip():
                raise InputError(f"{path}: row {line}, column {c}: expected it empty, as this row's finger has {k} knuckles")
        row = {"step": int(step),
               "p": [number(path, line, c, r[at[c]]) for c in pressures[:k]],
               "t": number(path, line, "t_n", r[at["t_n"]]),
               "theta": [number(path, line, c, r[at[c]]) for c in angles[:k]],
               "work": number(path, line, "work_nmm", r[at["work_nmm"]])}
        plans.setdefault((who, goal), []).append(row)
        if goal not in goals:
            goals.append(goal)
    for rs in plans.values():
        rs.sort(key=lambda x: x["step"])
    return n, goals, plans


def robustness_sigma(out):
    """The study's σ from study.yaml's robustness section (its own words), or None where it cannot be read."""
    try:
        with open(os.path.join(out, "study.yaml"), encoding="utf-8") as f:
            text = f.read()
    except (OSError, UnicodeDecodeError):
        return None
    m = re.search(r"^robustness:(.*(?:\n[ \t]+.*)*)", text, re.M)
    if not m:
        return None
    block = re.sub(r"#.*", "", m.group(1))
    s = re.search(r"\bsigma\s*:\s*([-+0-9.eE]+)", block)
    try:
        return float(s.group(1)) if s else None
    except ValueError:
        return None


def unit_label(name):
    """A variable's axis label: its name with the unit its suffix gives, e.g. 'finger.neutral_deg[1] (deg)'."""
    base = re.sub(r"\[\d+\]$", "", name)
    for suffix, unit in UNITS:
        if base.endswith(suffix):
            return f"{name} ({unit})"
    return name


def import_matplotlib():
    """matplotlib on the headless Agg backend, into the module's plt and Line2D."""
    global plt, Line2D
    import matplotlib
    matplotlib.use("Agg")  # headless
    import matplotlib.pyplot
    from matplotlib.lines import Line2D as line
    plt, Line2D = matplotlib.pyplot, line


def save(fig, path):
    tmp = path + ".tmp.png"
    try:
        fig.savefig(tmp, dpi=120, bbox_inches="tight")
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.remove(tmp)
    print(f"plot_design: wrote {path}", file=sys.stderr)


def legend_below(fig, axes, handles, labels=None, ncol=2, pad=0.012):
    """A legend under `axes` (below their tick labels and x labels), centred on them, in figure space.

    The axes' extents are measured without drawing the figure (their layout is fixed here, there is no
    layout engine), which keeps a figure to the renders its savefig makes."""
    if labels is None:
        labels = [h.get_label() for h in handles]
    renderer = fig.canvas.get_renderer()
    inv = fig.transFigure.inverted()
    y0 = min(inv.transform((0, a.get_tightbbox(renderer).y0))[1] for a in axes)
    x0 = min(a.get_position().x0 for a in axes)
    x1 = max(a.get_position().x1 for a in axes)
    return fig.legend(handles, labels, loc="upper center", bbox_to_anchor=((x0 + x1) / 2, y0 - pad),
                      bbox_transform=fig.transFigure, ncol=ncol, fontsize=8, frameon=False)


def note_below(fig, text, legend, pad=0.015):
    """Small text under `legend`, the lowest thing in the figure, centred on the figure."""
    renderer = fig.canvas.get_renderer()
    y0 = fig.transFigure.inverted().transform((0, legend.get_window_extent(renderer).y0))[1]
    fig.text(0.5, y0 - pad, text, ha="center", va="top", fontsize=8, color="0.25")


def strip_axes(strip, label):
    """A thin grey strip under an axes for the designs that have no value on its y axis."""
    strip.set_ylim(0, 1)
    strip.set_yticks([])
    strip.set_facecolor("0.94")
    strip.set_ylabel(label, rotation=0, ha="right", va="center", fontsize=8)
    strip.grid(axis="x", alpha=0.3)


def jitter(i):
    """A height in the strip that spreads designs of equal x apart, the same on every run."""
    return 0.2 + 0.6 * ((i * 0.6180339887) % 1.0)


def best_design(designs):
    """The feasible design of least energy (the first of equals, as the study picks it), or None."""
    best = None
    for d in designs:
        if d.feasible and (best is None or d.energy < best.energy):
            best = d
    return best


def counts_text(designs):
    """'30 designs, 24 feasible, 6 infeasible, 1 of them not a valid finger'."""
    feasible = sum(d.feasible for d in designs)
    invalid = sum(bool(d.invalid) for d in designs)
    text = f"{len(designs)} designs, {feasible} feasible"
    if len(designs) > feasible:
        text += f", {len(designs) - feasible} infeasible"
        if invalid:
            text += f", {invalid} of them not a valid finger"
    return text


def phase_styles(designs):
    """Per phase present, in file order: (marker, colour or None where the colour is the evaluation order)."""
    phases = []
    for d in designs:
        if d.phase not in phases:
            phases.append(d.phase)
    by_order = any(p in OPTIMISER_PHASES for p in phases)
    styles, spare = {}, iter(SPARE_MARKERS * 4)
    for k, p in enumerate(phases):
        marker = PHASE_MARKER.get(p) or next(spare)
        color = None if by_order else PHASE_COLOR.get(p, f"C{4 + k % 6}")
        styles[p] = (marker, color)
    return phases, styles, by_order


def pareto_figure(out, designs, goals, sigma):
    robust = any(d.robust is not None for d in designs)

    def y_of(d):
        return d.robust if robust else d.worst

    feasible = [d for d in designs if d.feasible]
    placed = [d for d in feasible if y_of(d) is not None]
    unplaced = [d for d in feasible if y_of(d) is None]  # with draws, but none reaching
    fig = plt.figure(figsize=(8.4, 5.8))
    if unplaced:
        gs = fig.add_gridspec(2, 1, height_ratios=[6, 1], hspace=0.06)
        ax = fig.add_subplot(gs[0])
        strip = fig.add_subplot(gs[1], sharex=ax)
        strip_axes(strip, "no draw\nreaching")
        ax.tick_params(labelbottom=False)
        bottom = strip
    else:
        ax = fig.add_subplot()
        strip = None
        bottom = ax
    phases, styles, by_order = phase_styles(feasible)
    numbers = [d.number for d in designs]
    # The evaluation order's colour scale, widened where there is only one design number.
    norm = plt.Normalize(min(numbers) - 0.5 * (min(numbers) == max(numbers)),
                         max(numbers) + 0.5 * (min(numbers) == max(numbers))) if numbers else None
    handles = []
    for p in phases:
        marker, color = styles[p]
        mine = [d for d in placed if d.phase == p]
        off = [d for d in unplaced if d.phase == p]
        kw = dict(marker=marker, s=30, edgecolors="0.2", linewidths=0.4, zorder=3)
        if by_order:
            kw.update(c=[d.number for d in mine], cmap="viridis", norm=norm)
        else:
            kw.update(color=color)
        if mine:
            ax.scatter([d.energy for d in mine], [y_of(d) for d in mine], **kw)
        if off:
            if by_order:
                kw["c"] = [d.number for d in off]
            strip.scatter([d.energy for d in off], [jitter(d.number) for d in off], **kw)
        label = f"{PHASE_TEXT.get(p, p)} ({len(mine) + len(off)} feasible)"
        handles.append(Line2D([], [], marker=marker, linestyle="none", color=color or "0.55",
                              markeredgecolor="0.2", markeredgewidth=0.4, label=label))
    if by_order and numbers:
        sm = plt.cm.ScalarMappable(norm=norm, cmap="viridis")
        cb = fig.colorbar(sm, ax=[ax] + ([strip] if strip else []), pad=0.02, fraction=0.04)
        cb.set_label("design number (evaluation order)", fontsize=8)
        cb.ax.tick_params(labelsize=7)
    front = sorted((d for d in placed if d.pareto), key=lambda d: (d.energy, y_of(d)))
    if front:
        ax.plot([d.energy for d in front], [y_of(d) for d in front], "-", color="k", linewidth=1.0, zorder=2)
        ax.scatter([d.energy for d in front], [y_of(d) for d in front], s=130, facecolors="none", edgecolors="k",
                   linewidths=1.3, zorder=4)
        handles.append(Line2D([], [], color="k", linewidth=1.0, marker="o", markersize=10, markerfacecolor="none",
                              label=f"Pareto front ({len(front)} design{'s' * (len(front) != 1)}), joined in energy order"))
        if robust and len(front) <= 12:
            for d in front:
                ax.annotate(f"{100 * d.draws:.0f} %", (d.energy, y_of(d)), xytext=(7, -10), textcoords="offset points",
                            fontsize=7, color="0.3")
    best = best_design(designs)
    if best is not None:
        where, y = (ax, y_of(best)) if y_of(best) is not None else (strip, jitter(best.number))
        where.scatter([best.energy], [y], marker="*", s=260, color="gold", edgecolors="k", linewidths=0.8, zorder=5)
        where.annotate(f"best: design {best.number}\n{best.energy:.1f} N·mm", (best.energy, y), xytext=(14, 12),
                       textcoords="offset points", fontsize=8,
                       bbox=dict(boxstyle="round,pad=0.25", fc="white", ec="0.5", lw=0.6),
                       arrowprops=dict(arrowstyle="-", color="0.4", lw=0.7))
        handles.append(Line2D([], [], marker="*", linestyle="none", markersize=13, color="gold", markeredgecolor="k",
                              label="best design (least energy)"))
    if not designs:
        ax.text(0.5, 0.5, "no designs", transform=ax.transAxes, ha="center", va="center", fontsize=12, color="0.4")
    elif not feasible:
        ax.text(0.5, 0.5, "no feasible design:\nevery design misses a goal or is not a valid finger",
                transform=ax.transAxes, ha="center", va="center", fontsize=10, color="0.4")
    ax.grid(alpha=0.3)
    bottom.set_xlabel(f"energy (N·mm): {ENERGY_TEXT}")
    if robust:
        at = f" at σ = {100 * sigma:g} % of K" if sigma is not None else " at σ"
        ax.set_ylabel(f"robustness (N·mm)\nthe per-episode oracle's mean{at}")
        what = "energy against robustness"
    else:
        ax.set_ylabel("the worst goal's energy (N·mm)")
        if any(d.oracle_reached for d in designs):
            what = "energy against the worst goal's energy (no design has draws reaching every goal)"
        else:
            what = "energy against the worst goal's energy (no robustness draws)"
    if not designs:
        what = "no designs"
    goal_text = f" (goals: {', '.join(goals)})" if goals else ""
    fig.suptitle(f"Design study{goal_text}: {what}")
    infeasible = len(designs) - len(feasible)
    ax.set_title(counts_text(designs) + ("; the infeasible have no energy and are not shown" if infeasible else ""),
                 fontsize=9)
    legend = legend_below(fig, [bottom], handles, ncol=2) if handles else None
    notes = []
    if robust and front and len(front) <= 12:
        notes.append("% beside a front design: its share of draws reaching the goal (the least over the goals)")
    if unplaced:
        notes.append(f"{len(unplaced)} feasible design{'s' * (len(unplaced) != 1)} with no draw reaching: "
                     "no robustness figure, marked in the strip")
    if notes and legend is not None:
        note_below(fig, "\n".join(notes), legend)
    save(fig, os.path.join(out, "pareto.png"))


def binned(values):
    """(index of a value's bin, the bins' x positions): each value its own bin where there are at most
    DISTINCT_AS_BINS distinct values, else equal-width bins over the observed range (no more than the values)."""
    distinct = sorted(set(values))
    if len(distinct) <= DISTINCT_AS_BINS:
        at = {v: k for k, v in enumerate(distinct)}
        return (lambda x: at[x]), distinct
    nb = min(EQUAL_BINS, len(distinct))
    lo, hi = distinct[0], distinct[-1]
    width = (hi - lo) / nb
    return (lambda x: min(int((x - lo) / width), nb - 1)), [lo + (k + 0.5) * width for k in range(nb)]


def mean(xs):
    return sum(xs) / len(xs) if xs else float("nan")


def partial_dependence_figure(out, variables, designs):
    # Each variable's values over the designs that have it (a finger of fewer knuckles has not all).
    columns = [[d.values[k] for d in designs if d.values[k] is not None] for k in range(len(variables))]
    varying = [(k, v) for k, v in enumerate(variables) if len(set(columns[k])) > 1]
    constant = [(v, columns[k][0]) for k, v in enumerate(variables) if len(set(columns[k])) == 1]
    title = f"Partial dependence: energy against each design variable ({counts_text(designs)})"
    if not varying:
        fig, ax = plt.subplots(figsize=(7, 3.6))
        ax.set_axis_off()
        if not designs:
            text = "no designs"
        elif not variables:
            text = "designs.csv has no design variable"
        else:
            text = "no design variable varies: every design has\n" + "\n".join(f"{v} = {x:.10g}" for v, x in constant)
        ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=11, color="0.4")
        fig.suptitle(title, fontsize=11)
        save(fig, os.path.join(out, "partial_dependence.png"))
        return
    ncol = min(3, len(varying))
    nrow = math.ceil(len(varying) / ncol)
    height = 4.3 * nrow
    fig = plt.figure(figsize=(5.4 * ncol, height))
    # The panels start 0.75 in under the top, whatever the rows: room for the title and no more.
    outer = fig.add_gridspec(nrow, ncol, hspace=0.55, wspace=0.5, top=1 - 0.75 / height)
    bottoms = []
    for i, (k, name) in enumerate(varying):
        inner = outer[i // ncol, i % ncol].subgridspec(2, 1, height_ratios=[5, 1], hspace=0.08)
        ax = fig.add_subplot(inner[0])
        strip = fig.add_subplot(inner[1], sharex=ax)
        bottoms.append(strip)
        index, xs = binned(columns[k])
        energy = [[] for _ in xs]
        total = [0] * len(xs)
        ok = [0] * len(xs)
        having = [d for d in designs if d.values[k] is not None]
        for d in having:
            b = index(d.values[k])
            total[b] += 1
            if d.feasible:
                ok[b] += 1
                energy[b].append(d.energy)
        good = [d for d in having if d.feasible]
        bad = [d for d in having if not d.feasible]
        ax.scatter([d.values[k] for d in good], [d.energy for d in good], s=12, color="0.6", alpha=0.8, linewidths=0,
                   zorder=2)
        ax.plot(xs, [mean(e) for e in energy], "-o", color="C0", markersize=4, linewidth=1.6, zorder=3)
        ax2 = ax.twinx()
        ax2.plot(xs, [100.0 * o / t if t else float("nan") for o, t in zip(ok, total)], "--", color="C2",
                 marker=".", linewidth=1.2)
        ax2.set_ylim(-5, 105)
        ax2.set_ylabel("feasible (%)", color="C2", fontsize=8)
        ax2.tick_params(axis="y", colors="C2", labelsize=7)
        if not good:
            ax.set_yticks([])  # no energy to scale
            ax.text(0.5, 0.5, "no feasible design", transform=ax.transAxes, ha="center", va="center", color="0.4")
        strip.plot([d.values[k] for d in bad], [jitter(d.number) for d in bad], "x", color="C3", markersize=4,
                   markeredgewidth=1.0, linestyle="none")
        strip_axes(strip, "infeasible")
        strip.set_xlabel(unit_label(name), fontsize=9)
        ax.tick_params(labelbottom=False)
        ax.set_ylabel("energy (N·mm)")
        ax.grid(alpha=0.3)
        ax.set_title(name, fontsize=10)
    fig.suptitle(title, fontsize=12)
    handles = [Line2D([], [], marker="o", linestyle="none", color="0.6", markersize=4, label="a feasible design's energy"),
               Line2D([], [], marker="o", color="C0", markersize=4, linewidth=1.6,
                      label="mean energy of the feasible designs per bin"),
               Line2D([], [], marker=".", linestyle="--", color="C2", linewidth=1.2,
                      label="share of the bin's designs feasible (right axis)"),
               Line2D([], [], marker="x", linestyle="none", color="C3", markersize=5,
                      label="infeasible design (no energy), in the strip")]
    last_row = [b for i, b in enumerate(bottoms) if i // ncol == nrow - 1]
    legend = legend_below(fig, last_row if len(last_row) == ncol else bottoms, handles, ncol=2)
    notes = [f"energy: {ENERGY_TEXT}; bins: each value its own where a variable has at most {DISTINCT_AS_BINS} "
             f"distinct values, else {EQUAL_BINS} of equal width over its range"]
    if constant:
        notes.append("constant, not shown: " + ", ".join(f"{v} = {x:.10g}" for v, x in constant))
    note_below(fig, "\n".join(notes), legend)
    save(fig, os.path.join(out, "partial_dependence.png"))


def total_work(rows):
    return rows[-1]["work"] if rows else None


def best_controls_figure(out, plan, design_goals, best):
    n, plan_goals, plans = plan
    goals = [g for g in design_goals if g in plan_goals] + [g for g in plan_goals if g not in design_goals]
    ncol = len(goals)
    fig, axes = plt.subplots(3, max(1, ncol), figsize=(max(5.6, 4.9 * ncol), 8.4), sharex="col", squeeze=False)
    fig.subplots_adjust(hspace=0.12, wspace=0.28)
    for c, goal in enumerate(goals):
        ap, at, aq = axes[0][c], axes[1][c], axes[2][c]
        parts = []
        for who, style in (("best", "-"), ("base", "--")):
            rows = plans.get((who, goal), [])
            work = total_work(rows)
            parts.append(f"{who} {work:.1f} N·mm" if work is not None else f"{who}: unreachable")
            if not rows:
                continue
            steps = [r["step"] for r in rows]
            for j in range(len(rows[0]["p"])):  # this finger's knuckles
                ap.plot(steps, [r["p"][j] for r in rows], style, color=f"C{j}", linewidth=1.4)
                aq.plot(steps, [r["theta"][j] for r in rows], style, color=f"C{j}", linewidth=1.4)
            at.plot(steps, [r["t"] for r in rows], style, color="k", linewidth=1.4)
        ap.set_title(f"{goal}: {', '.join(parts)}", fontsize=10)
        aq.set_xlabel("step")
        for a in (ap, at, aq):
            a.grid(alpha=0.3)
    if not goals:
        axes[0][0].text(0.5, 0.5, "best_plan.csv has no rows", transform=axes[0][0].transAxes, ha="center",
                        va="center", color="0.4")
    axes[0][0].set_ylabel("knuckle pressure P (psi)")
    axes[1][0].set_ylabel("tendon tension T (N)")
    axes[2][0].set_ylabel("joint angle θ (deg)")
    who = f"design {best.number}" if best is not None else "the best design"
    fig.suptitle(f"Control sequences along each goal's path: {who} (solid) against the base (dashed)")
    handles = [Line2D([], [], color=f"C{j}", linewidth=1.4, label=f"knuckle {j + 1}: P{j + 1}, θ{j + 1}") for j in range(n)]
    handles.append(Line2D([], [], color="k", linewidth=1.4, label="tendon tension T"))
    handles.append(Line2D([], [], color="0.35", linestyle="-", linewidth=1.4, label=f"best: {who}"))
    handles.append(Line2D([], [], color="0.35", linestyle="--", linewidth=1.4, label="base scenario"))
    legend = legend_below(fig, list(axes[2]), handles, ncol=min(len(handles), 4))
    note_below(fig, "title: each design's total positive work along the path (the last row's work_nmm); "
                    "unreachable: best_plan.csv has no rows of that design for the goal", legend)
    save(fig, os.path.join(out, "best_controls.png"))


def main():
    if len(sys.argv) != 2:
        print("plot_design: usage: plot_design.py DIR   (reads DIR/designs.csv, DIR/best_plan.csv; writes DIR/*.png)",
              file=sys.stderr)
        sys.exit(2)
    out = sys.argv[1]
    try:
        if not os.path.isdir(out):
            raise InputError(f"{out}: no such folder; expected a `knuckle design` output folder")
        variables, goals, designs = read_designs(os.path.join(out, "designs.csv"))
        plan_path = os.path.join(out, "best_plan.csv")
        plan = read_plan(plan_path) if os.path.exists(plan_path) else None
    except InputError as e:
        print(f"plot_design: {e}", file=sys.stderr)
        sys.exit(1)
    import_matplotlib()
    pareto_figure(out, designs, goals, robustness_sigma(out))
    partial_dependence_figure(out, variables, designs)
    if plan is not None:
        best_controls_figure(out, plan, goals, best_design(designs))


if __name__ == "__main__":
    main()
