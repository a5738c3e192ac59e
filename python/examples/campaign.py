"""A small encounter campaign from Python, and its safety plots.

Flies scenarios/campaigns/example.toml (the arms none, quatvo, fixed:45 and
orca) on this machine, writes the campaign folder as `quatvo campaign`
would, and draws with matplotlib:

- the CDF of the minimum separation per arm, with r_ps marked;
- the risk ratio per arm with its 95 % exact conditional interval;
- the drawn horizontal miss distance against the approach angle for the
  quatvo arm, losses of separation in red.

    python python/examples/campaign.py --encounters 200 --out out/campaign
"""

from __future__ import annotations

import argparse
import tomllib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import quatvo  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--file", type=Path, default=ROOT / "scenarios/campaigns/example.toml")
    ap.add_argument("--encounters", type=int, default=200)
    ap.add_argument("--out", type=Path, default=ROOT / "out/campaign-py")
    a = ap.parse_args()

    whole = quatvo.campaign.run(a.file, a.out, encounters=a.encounters)
    s = whole.summary
    rows = whole.rows().to_pydict()
    arm = np.array(rows["arm"])
    sep = np.array(rows["min_separation_m"])
    campaign = tomllib.loads(a.file.read_text())
    base = tomllib.loads((a.file.parent / campaign["base"]).read_text())
    r_ps = base["avoidance"]["protected_radius_m"]

    fig, axes = plt.subplots(1, 3, figsize=(16, 4.8))
    ax = axes[0]
    for name in s["arms"]:
        x = np.sort(sep[arm == name])
        ax.step(x, np.arange(1, x.size + 1) / x.size, where="post", label=name)
    ax.axvline(r_ps, color="k", ls="--", lw=1, label="r_ps")
    ax.set(xlabel="minimum separation (m)", ylabel="share of encounters", title="Minimum separation")
    ax.legend()

    ax = axes[1]
    names = [n for n in s["arms"] if n != "none"]
    rr = [s["arms"][n]["risk_ratio"] or 0.0 for n in names]
    ci = [s["arms"][n]["risk_ratio_ci95"] or [0.0, 0.0] for n in names]
    err = np.array([[r - c[0] for r, c in zip(rr, ci)], [c[1] - r for r, c in zip(rr, ci)]])
    ax.bar(names, rr, yerr=np.clip(err, 0, None), capsize=6, color="tab:blue")
    ax.set(ylabel="risk ratio against none", title="Risk ratio (95 % exact conditional)")

    ax = axes[2]
    q = arm == "quatvo"
    angle = np.degrees(np.array(rows["drawn_approach_angle_rad"]))[q]
    miss = np.array(rows["drawn_horizontal_miss_m"])[q]
    los = np.array(rows["los"])[q]
    ax.scatter(angle[~los], miss[~los], s=10, label="kept r_ps")
    ax.scatter(angle[los], miss[los], s=18, color="tab:red", label="loss of separation")
    ax.set(xlabel="approach angle (deg)", ylabel="drawn horizontal miss (m)", title="quatvo arm")
    ax.legend()

    fig.tight_layout()
    png = a.out / "safety.png"
    fig.savefig(png, dpi=110)
    for name, arm_s in s["arms"].items():
        print(f"{name:<10} LoS {arm_s['los']:>5} of {s['encounters']}, risk ratio {arm_s['risk_ratio']}")
    print(f"wrote {a.out} and {png}")


if __name__ == "__main__":
    main()
