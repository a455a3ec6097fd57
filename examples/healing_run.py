"""A default healing run: simulate, save to NetCDF, plot the healing curve.

    python examples/healing_run.py [OUT_DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

import morphowound as mw
from morphowound.figures.healing import plot_healing_curve


def main(out_dir: str = "out", until: float = 25.0) -> mw.Result:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    params = mw.parameters()  # Table 1 with m = n = 0.1 (bowden2016)
    result = mw.simulate(params, until=until)
    result.to_netcdf(out / "healing.nc")
    plot_healing_curve(result.to_xarray()).savefig(out / "healing.png", dpi=120)
    a = result.wound_radius
    print(f"T_res = {result.reference.T_res:.5f} MPa; a(0) = {a[0]:.3f} mm, "
          f"a({until:g}) = {a[-1]:.4f} mm")
    return result


if __name__ == "__main__":
    main(*sys.argv[1:2])
