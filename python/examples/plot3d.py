"""A run in 3-D with matplotlib: every UAV's path, each obstacle's path and
protected sphere at the moment of minimum separation, and the avoidance
velocity while avoiding. (The rerun viewer shows the same scene on a
timeline: quatvo.rerun.log_run.)

    python python/examples/plot3d.py scenarios/examples/two-obstacles.toml --out run.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import quatvo  # noqa: E402


def xyz(cols):
    # NED drawn as north, east, up.
    return np.asarray(cols["x_n_m"]), np.asarray(cols["y_n_m"]), -np.asarray(cols["z_n_m"])


def sphere(ax, c, r, color):
    u, v = np.mgrid[0 : 2 * np.pi : 24j, 0 : np.pi : 12j]
    ax.plot_wireframe(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v),
                      c[2] + r * np.cos(v), color=color, lw=0.4, alpha=0.6)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", type=Path)
    ap.add_argument("--out", type=Path, default=Path("run-3d.png"))
    a = ap.parse_args()
    r = quatvo.run(a.scenario)
    fig = plt.figure(figsize=(9, 7))
    ax = fig.add_subplot(projection="3d")
    t_min = r.summary.get("min_separation_time_s") or 0.0
    for name in r.uavs:
        x, y, z = xyz(r.trajectories[name])
        ax.plot(x, y, z, lw=1.6, label=name)
        g = r.guidance_by_uav[name]
        t = np.asarray(r.trajectories[name]["t_s"])
        on = np.flatnonzero(np.asarray(g["mode_y"]) == 1)[::4]
        for k in on:
            i = min(np.searchsorted(t, g["t_s"][k]), t.size - 1)
            v = np.array([g["v_avo_x_m_s"][k], g["v_avo_y_m_s"][k], -g["v_avo_z_m_s"][k]], dtype=float)
            ax.quiver(x[i], y[i], z[i], *(4.0 * v), color="tab:red", lw=0.8)
    for i, o in enumerate(r.obstacles):
        x, y, z = xyz(o)
        ax.plot(x, y, z, "k--", lw=1, label=f"obstacle {i}")
        k = min(np.searchsorted(np.asarray(o["t_s"]), t_min), len(x) - 1)
        sphere(ax, (x[k], y[k], z[k]), o["protected_radius_m"] or r.protected_radius_m, "grey")
    ax.set(xlabel="north (m)", ylabel="east (m)", zlabel="up (m)",
           title=f"{r.summary['scenario']}: min separation {r.summary['min_separation_m']:.1f} m "
                 f"(r_ps {r.protected_radius_m:.0f} m); red: v_avo while avoiding")
    ax.set_aspect("equal")
    ax.view_init(elev=22, azim=-60)
    ax.legend(loc="upper left")
    fig.tight_layout()
    fig.savefig(a.out, dpi=100)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
