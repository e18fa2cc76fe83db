#!/usr/bin/env python3
"""Draws fig4_calibration.png of a `knuckle calibrate --out` folder with matplotlib: per knuckle, K against P
as in the paper's Fig. 4.

Usage: tools/plot_calibration.py OUT_DIR     (reads OUT_DIR/fit.json, writes OUT_DIR/fig4_calibration.png)
Each panel: the readings K_obs = r T / deflection (coloured by the deflection, which is where a knuckle that
stiffens as it bends shows), the fitted map K0 (1 + alpha P) with its band at +-sigma, and the table map
(monotone, per pressure level) where one was fitted into the fragment. The PNG is written under a
temporary name and renamed, so a failed run leaves no half-written file.
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")  # headless
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    with open(os.path.join(out, "fit.json")) as f:
        fit = json.load(f)
    knuckles = fit["knuckles"]
    cols = min(3, len(knuckles))
    rows = math.ceil(len(knuckles) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols + 1, 3.8 * rows), squeeze=False, layout="constrained")
    deflections = [abs(p["deflection_deg"]) for k in knuckles for p in k["points"]]
    vmax = max(deflections) if deflections else 1.0
    scatter = None
    for i, k in enumerate(knuckles):
        ax = axes[i // cols][i % cols]
        lin = k["linear"]
        pts = k["points"]
        p_max = max([p["p_psi"] for p in pts] + [1e-9])
        grid = [p_max * s / 100 for s in range(101)]
        line = [lin["k0_nmm_per_rad"] * (1 + lin["alpha_per_psi"] * p) for p in grid]
        sigma = lin["sigma"]
        ax.fill_between(grid, [v * (1 - sigma) for v in line], [v * (1 + sigma) for v in line], color="C0", alpha=0.15,
                        lw=0, label=f"map ± σ (σ = {sigma:.3g})")
        rejected = k["linear_rejected"]
        ax.plot(grid, line, color="C0", lw=1.5, ls="--" if rejected else "-",
                label=f"K0 (1 + αP): K0 = {lin['k0_nmm_per_rad']:.4g}, α = {lin['alpha_per_psi']:.4g}"
                + (" (rejected)" if rejected else ""))
        scatter = ax.scatter([p["p_psi"] for p in pts], [p["k_obs"] for p in pts],
                             c=[abs(p["deflection_deg"]) for p in pts], cmap="viridis", vmin=0, vmax=vmax, s=18,
                             zorder=3, label="readings r T / Δθ")
        if k["map"] == "table":
            t = k["table"]
            ax.plot([v["p_psi"] for v in t], [v["k_nmm_per_rad"] for v in t], color="C3", marker="s", ms=4, lw=1.2,
                    label="table (monotone)")
        ax.set_title(f"knuckle {k['knuckle']}")
        ax.set_xlabel("pressure P (psi)")
        ax.set_ylabel("stiffness K (N·mm/rad)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left")
    for j in range(len(knuckles), rows * cols):
        axes[j // cols][j % cols].axis("off")
    if scatter is not None:
        fig.colorbar(scatter, ax=axes.ravel().tolist(), label="deflection |Δθ| (deg)", shrink=0.9)
    fig.suptitle(f"Stiffness against pressure, fitted from {os.path.basename(fit['source'])} "
                 f"(baseline {fit['baseline']})", fontsize=10)
    path = os.path.join(out, "fig4_calibration.png")
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=120)
    plt.close(fig)
    os.replace(tmp, path)


if __name__ == "__main__":
    main()
