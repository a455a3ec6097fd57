"""The study of docs/stability.md: where the healing annulus loses stability, over (k, f),
mu, the circumferential rate m and the domain radius B. Regenerates the page's table
(stability_study.json) and figures (docs/images/stability_*.png):

    .venv/bin/python docs/stability_study.py                  # about 3 minutes on 2 cores
    .venv/bin/python docs/stability_study.py --figures-only   # redraw from the JSON

Each run: 25 days, outputs every 0.25 day, modes 2 ... 120, follower edge loads.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

import morphowound as mw

HERE = Path(__file__).resolve().parent
TIMES = np.linspace(0.0, 25.0, 101)


def first_crossing(t: np.ndarray, y: np.ndarray) -> float:
    k = np.nonzero((y[:-1] > 0) & (y[1:] <= 0))[0]
    if not k.size:
        return math.nan
    i = int(k[0])
    return float(np.interp(0.0, [y[i + 1], y[i]], [t[i + 1], t[i]]))


def analyse(**values: float) -> dict[str, float | None]:
    res = mw.simulate(mw.parameters(**values), until=25.0, times=TIMES, throw=False)
    st = mw.stability(res, "2:120")
    t = st.time.values
    margin = st["margin"].values
    modes = st.mode.values
    # the first loss of stability among the wrinkling modes n >= 3 (n = 2 is the
    # ovalisation of the hole), and the short-wave (half-space) criterion at the edge
    crossings = [first_crossing(t, margin[:, j]) for j in range(1, modes.size)]
    finite = [(c, int(modes[j + 1])) for j, c in enumerate(crossings) if math.isfinite(c)]
    wr = min(finite) if finite else (math.nan, None)

    def num(x: float) -> float | None:
        return float(x) if math.isfinite(x) else None

    return {**values, "status": res.status.value, "a25": float(res.wound_radius[-1]),
            "onset": num(float(st["onset_time"])),
            "onset_mode": (None if not math.isfinite(float(st["onset_mode"]))
                           else int(st["onset_mode"])),
            "n2_onset": num(first_crossing(t, margin[:, 0])),
            "wrinkle_onset": num(wr[0]), "wrinkle_mode": wr[1],
            "short_wave": num(first_crossing(t, st["half_space"].values)),
            "min_ratio": float(np.nanmin(st["edge_stretch_ratio"].values[8:]))}


def main() -> None:
    out: dict[str, object] = {}
    ks, fs = [0.05, 0.1, 0.2, 0.4, 0.8], [0.1, 0.2, 0.3, 0.4, 0.6, 0.8]
    out["kf"] = [analyse(k=k, f=f) for k in ks for f in fs]
    out["mu"] = [analyse(mu=mu) for mu in (0.1, 0.15, 0.2, 0.3, 0.4)]
    out["m"] = [analyse(m=m) for m in (0.0, 0.05, 0.1, 0.2, 0.4)]
    out["B"] = [analyse(B=b) for b in (10.0, 20.0, 40.0)]
    res = mw.simulate(mw.parameters(), until=25.0, times=TIMES)
    dead = mw.stability(res, "2:120", load="dead")
    out["table1_dead"] = {"onset": None if not math.isfinite(float(dead["onset_time"]))
                          else float(dead["onset_time"]),
                          "least_margin": float(np.nanmin(dead["critical_margin"].values))}
    (HERE / "stability_study.json").write_text(json.dumps(out, indent=1))
    figures(out, res)


def figures(out: dict[str, object], res: mw.Result) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from morphowound.wrinkling import plot_stability

    kf = out["kf"]
    assert isinstance(kf, list)
    ks = sorted({r["k"] for r in kf})
    fs = sorted({r["f"] for r in kf})
    fig = Figure(figsize=(11, 4.2), layout="constrained")
    axes = fig.subplots(1, 2)
    for ax, key, mode_key, title in ((axes[0], "onset", "onset_mode", "first loss (any n)"),
                                     (axes[1], "wrinkle_onset", "wrinkle_mode",
                                      "first wrinkle (n >= 3)")):
        grid = np.full((len(ks), len(fs)), np.nan)
        for r in kf:
            v = r[key]
            grid[ks.index(r["k"]), fs.index(r["f"])] = np.nan if v is None else v
        im = ax.imshow(grid, origin="lower", cmap="viridis", vmin=0, vmax=25, aspect="auto")
        for r in kf:
            i, j = ks.index(r["k"]), fs.index(r["f"])
            label = "stable" if r[key] is None else f"{r[key]:.1f}\nn={r[mode_key]}"
            ax.text(j, i, label, ha="center", va="center", fontsize=7,
                    color="w" if r[key] is not None and r[key] < 15 else "k")
        ax.set_xticks(range(len(fs)), [f"{f:g}" for f in fs])
        ax.set_yticks(range(len(ks)), [f"{k:g}" for k in ks])
        ax.set_xlabel("contraction f [MPa/mm]")
        ax.set_ylabel("radial growth rate k [1/(MPa day)]")
        ax.add_patch(matplotlib.patches.Rectangle((fs.index(0.2) - 0.5, ks.index(0.2) - 0.5),
                                                  1, 1, fill=False, ec="r", lw=2))
        ax.set_title(f"{title}: onset day (Table 1 boxed)")
    fig.colorbar(im, ax=axes, label="onset [day]")
    fig.savefig(HERE / "images" / "stability_kf.png", dpi=130)

    fig = Figure(figsize=(11, 3.8), layout="constrained")
    axes = fig.subplots(1, 3)
    for ax, key, label in ((axes[0], "mu", "mu [MPa]"), (axes[1], "m", "m [1/(MPa day)]"),
                           (axes[2], "B", "B [mm]")):
        rows = out[key]
        assert isinstance(rows, list)
        x = [r[key] for r in rows]
        for field, style, name in (("n2_onset", "o-", "n = 2"),
                                   ("wrinkle_onset", "s--", "n >= 3"),
                                   ("short_wave", "^:", "short-wave limit")):
            y = [np.nan if r[field] is None else r[field] for r in rows]
            ax.plot(x, y, style, label=name)
        stable = [r[key] for r in rows if r["onset"] is None]
        ax.plot(stable, [25.0] * len(stable), "kx", ms=8, label="stable to day 25")
        ax.set_xlim(min(x) - 0.05 * (max(x) - min(x)), max(x) + 0.05 * (max(x) - min(x)))
        ax.set_xlabel(label)
        ax.set_ylabel("onset [day]")
        ax.set_ylim(0, 26)
        ax.axvline({"mu": 0.2, "m": 0.1, "B": 20.0}[key], color="r", lw=0.8)
        ax.legend(fontsize=7)
    fig.savefig(HERE / "images" / "stability_parameters.png", dpi=130)
    plot_stability(mw.stability(res, "2:120"), modes=[2, 3, 10, 40, 120]).savefig(
        HERE / "images" / "stability_table1.png", dpi=130)


if __name__ == "__main__":
    import sys

    if "--figures-only" in sys.argv:  # redraw from stability_study.json
        figures(json.loads((HERE / "stability_study.json").read_text()),
                mw.simulate(mw.parameters(), until=25.0, times=TIMES))
    else:
        main()
