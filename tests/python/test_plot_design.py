"""tools/plot_design.py on small synthetic `knuckle design` folders: it writes real PNGs of sensible
size and no temporary file, draws best_controls.png only when best_plan.csv is there, works for a
study without robustness draws and for one without designs, and a malformed input (a missing column,
a cell that is not a number) exits 1 naming the file, the row and the column, with no PNG written.
Needs only the interpreter's matplotlib (python3-matplotlib), not the built package."""
import csv
import os
import struct
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "tools", "plot_design.py")
GOALS = ("pinch", "wrap")
VARIABLES = ("finger.k0_nmm_per_rad[1]", "finger.alpha_per_psi[2]", "finger.tension_max_n", "finger.neutral_deg[1]")
GOAL_FIELDS = ("reached", "miss_deg", "energy_nmm", "steps", "oracle_reached", "oracle_mean_nmm", "oracle_sd_nmm")
HEADER = (["design", "phase", "hash", *VARIABLES, "feasible", "energy_nmm", "worst_energy_nmm", "robust_nmm",
           "draws_reached", "pareto"] + [f"{g}_{f}" for g in GOALS for f in GOAL_FIELDS] + ["invalid"])
INVALID = "finger.moment_arm_mm[1] = 0 is not a valid finger: expected a moment arm > 0 mm, got 0"
PNGS = ("pareto.png", "partial_dependence.png", "best_controls.png")


def design_rows(n=30, draws=4):
    """n designs as designs.csv prints them: a global then a local pass, every fifth infeasible (a goal
    unreachable), design 7 not a valid finger, the front a few designs; no robustness figures if draws is 0."""
    rows = []
    for i in range(n):
        k0 = 70 + 60 * ((i * 7) % n) / n
        alpha = (0.2, 0.3, 0.4)[i % 3]
        tension = (100, 125, 150, 175)[i % 4]
        invalid = INVALID if i == 7 else ""
        feasible = not invalid and i % 5 != 2
        pinch = 100 + 2.5 * k0 - 80 * alpha + 0.1 * tension
        wrap = 60 + 0.8 * k0 + 40 * alpha
        energy, worst = pinch + wrap, max(pinch, wrap)
        robust = energy * (1.05 + 0.01 * (i % 4))
        reach_draws = draws if i % 6 else draws // 2
        row = [i, "global" if i < 20 else "local", f"{i * 2654435761 % 2 ** 64:016x}",
               repr(k0), repr(alpha), repr(tension), "40"]
        row += [int(feasible), f"{energy:.4f}" if feasible else "", f"{worst:.4f}" if feasible else "",
                f"{robust:.4f}" if feasible and draws else "",
                f"{(reach_draws / draws) if draws and not invalid else 0:.4f}", int(i in (0, 3, 11, 24))]
        for g, e in zip(GOALS, (pinch, wrap)):
            reached = not invalid and (g == "pinch" or i % 5 != 2)
            row += [int(reached), "" if invalid else (f"{-1.5:.4f}" if reached else "12.3000"),
                    f"{e:.4f}" if reached else "", str(60 + i) if reached else "",
                    reach_draws if reached and draws else 0,
                    f"{e * 1.04:.4f}" if reached and draws else "", f"{e * 0.1:.4f}" if reached and draws else ""]
        row.append(invalid)
        rows.append(row)
    return rows


def write_designs(folder, rows, header=HEADER):
    with open(os.path.join(folder, "designs.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)


def write_plan(folder, knuckles=3):
    """best_plan.csv: the best design and the base on both goals, the base missing the wrap."""
    header = (["design", "goal", "step", "action"] + [f"p{j}_psi" for j in range(1, knuckles + 1)] + ["t_n"]
              + [f"theta{j}_deg" for j in range(1, knuckles + 1)] + ["work_nmm"])
    rows = []
    for who, scale in (("best", 1.0), ("base", 1.3)):
        for goal, steps in (("pinch", 12), ("wrap", 9)):
            if who == "base" and goal == "wrap":
                continue
            work = 0.0
            for s in range(steps + 1):
                work += 0 if s == 0 else 6.0 * scale
                rows.append([who, goal, s, -1 if s == 0 else s % (2 * knuckles + 2)]
                            + [f"{min(s, 6 + j) * 0.5 * scale:.4f}" for j in range(knuckles)] + [f"{s * 0.8:.4f}"]
                            + [f"{40 * (j == 0) + s * (3 - j) * scale:.4f}" for j in range(knuckles)] + [f"{work:.4f}"])
    with open(os.path.join(folder, "best_plan.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)


def run(folder):
    return subprocess.run([sys.executable, SCRIPT, str(folder)], capture_output=True, text=True, timeout=120)


def png_size(path):
    """(width, height) from the PNG signature and its IHDR chunk."""
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR", f"{path} is not a PNG"
    return struct.unpack(">II", head[16:24])


def pngs(folder):
    return sorted(f for f in os.listdir(folder) if f.endswith(".png"))


def check_written(folder, run_result, names):
    assert run_result.returncode == 0, run_result.stderr
    assert run_result.stdout == ""
    assert run_result.stderr.splitlines() == [f"plot_design: wrote {os.path.join(str(folder), n)}" for n in names]
    assert pngs(folder) == sorted(names)
    for n in names:
        width, height = png_size(os.path.join(folder, n))
        assert 400 <= width <= 6000 and 300 <= height <= 6000, (n, width, height)
    # Only the inputs and the PNGs: no temporary file left behind.
    inputs = [f for f in ("designs.csv", "best_plan.csv") if os.path.exists(os.path.join(folder, f))]
    assert sorted(os.listdir(folder)) == sorted(inputs + list(names))


@pytest.fixture(scope="module")
def full(tmp_path_factory):
    folder = tmp_path_factory.mktemp("full")
    write_designs(folder, design_rows())
    write_plan(folder)
    return folder, run(folder)


def test_a_study_with_a_best_plan_gives_the_three_plots(full):
    folder, result = full
    check_written(folder, result, ("pareto.png", "partial_dependence.png", "best_controls.png"))
    with open(os.path.join(folder, "designs.csv")) as f:
        assert f'"{INVALID}"' in f.read()  # the message with a comma is quoted, as designs.csv has it
    # Three varying variables in one row of panels, each with its strip: wider than tall.
    width, height = png_size(os.path.join(folder, "partial_dependence.png"))
    assert width > height
    # One column per goal.
    width, height = png_size(os.path.join(folder, "best_controls.png"))
    assert width > 900


def test_without_best_plan_and_without_robustness_there_are_two_plots(tmp_path):
    write_designs(tmp_path, design_rows(draws=0))
    check_written(tmp_path, run(tmp_path), ("pareto.png", "partial_dependence.png"))


def test_a_study_of_one_knuckle_and_no_design_reaching_a_draw(tmp_path):
    rows = design_rows(n=12)
    for r in rows:  # the feasible design 4 has draws, none reaching: no robustness figure
        if r[0] == 4:
            r[HEADER.index("robust_nmm")] = ""
            r[HEADER.index("draws_reached")] = "0.0000"
    write_designs(tmp_path, rows)
    write_plan(tmp_path, knuckles=1)
    check_written(tmp_path, run(tmp_path), PNGS)


def test_a_header_only_designs_csv_still_gives_both_study_plots(tmp_path):
    write_designs(tmp_path, [])
    check_written(tmp_path, run(tmp_path), ("pareto.png", "partial_dependence.png"))


def failure(folder):
    result = run(folder)
    assert result.returncode == 1, result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("plot_design: "), result.stderr
    assert pngs(folder) == [] and not any(".tmp" in f for f in os.listdir(folder))
    return lines[0]


@pytest.mark.parametrize("column", ["energy_nmm", "phase", "wrap_miss_deg", "invalid"])
def test_a_missing_column_is_named_and_no_png_is_written(tmp_path, column):
    at = HEADER.index(column)
    write_designs(tmp_path, [r[:at] + r[at + 1:] for r in design_rows()], HEADER[:at] + HEADER[at + 1:])
    write_plan(tmp_path)
    message = failure(tmp_path)
    assert "designs.csv" in message and column in message


def test_a_non_numeric_energy_names_the_file_row_and_column(tmp_path):
    rows = design_rows()
    rows[4][HEADER.index("energy_nmm")] = "lots"  # design 4 is feasible; its row is line 6 (the header is row 1)
    write_designs(tmp_path, rows)
    message = failure(tmp_path)
    assert "designs.csv" in message and "row 6" in message and "energy_nmm" in message and "'lots'" in message


def test_a_bad_best_plan_writes_no_plot_at_all(tmp_path):
    write_designs(tmp_path, design_rows())
    write_plan(tmp_path)
    path = os.path.join(tmp_path, "best_plan.csv")
    with open(path) as f:
        lines = f.read().splitlines()
    cells = lines[3].split(",")
    cells[lines[0].split(",").index("t_n")] = "x"
    lines[3] = ",".join(cells)
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    message = failure(tmp_path)
    assert "best_plan.csv" in message and "row 4" in message and "t_n" in message


def test_a_missing_designs_csv_is_an_error(tmp_path):
    write_plan(tmp_path)
    message = failure(tmp_path)
    assert "designs.csv" in message and "no such file" in message
