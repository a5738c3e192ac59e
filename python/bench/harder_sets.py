"""The harder sets' table (issue 22 §3, docs/safety.md): for each campaign
folder, every arm's NMACs with the risk ratio against no avoidance (from
summary.json), and quatvo's NMACs against each baseline's on the same
encounters, as a ratio with the exact conditional interval the campaigns
use against `none` (Clopper–Pearson on x / (x + y), x quatvo's count, y
the baseline's, as a ratio), from runs.parquet. Also the losses of the
100 m sphere, the avoidable NMACs (the physical limit's verdict at the
first warning) and the share of encounters with more than 2 mode
switches. With `--closing-below V` (m/s), a second table: per arm, the
encounters whose drawn closing speed ‖v_own − v_intruder‖ (from the drawn
intruder speed, approach angle and climb, the ownship level at the bases'
40 m/s) is below V, as the issue's co-flying set takes them (0–10 m/s),
with their mode switches and NMACs, and every arm's extra time.

    python python/bench/harder_sets.py [--closing-below V] DIR [DIR ...]
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import pyarrow.parquet as pq
from scipy.stats import beta

# The arms quatvo's NMACs are compared with on the same encounters: the
# baselines and ablations, quatvo with the turn buffer (D53), with the
# resume logic (D54), in the vertical plane alone (D55), levelling off
# (D56), with the vertical bound (D57) and with its planes while an
# intruder turns (D59's ablation).
BASELINES = [
    "quatvo-straight", "quatvo-turn-buffer", "quatvo-planes-when-turning",
    "quatvo-resume", "quatvo-vertical",
    "quatvo-vertical-resume", "quatvo-vertical-level", "quatvo-vertical-resume-level",
    "quatvo-bounded", "quatvo-vertical-bounded",
    "paper", "fixed:45", "orca", "orca-plain", "tcas-like", "mvp",
]


def ratio_ci(x: int, y: int) -> tuple[float, float, float]:
    """x / y with the 95 % exact conditional interval (Clopper–Pearson on
    p = x / (x + y), mapped by p / (1 − p))."""
    n = x + y
    if n == 0:
        return float("nan"), 0.0, float("inf")
    lo = beta.ppf(0.025, x, y + 1) if x > 0 else 0.0
    hi = beta.ppf(0.975, x + 1, y) if y > 0 else 1.0
    r = (lambda p: p / (1 - p) if p < 1 else float("inf"))
    return (x / y if y else float("inf")), r(lo), r(hi)


def load(folder: Path) -> tuple[dict, dict[str, list[dict]]]:
    """A campaign folder's summary.json and its runs.parquet rows by arm."""
    s = json.loads((folder / "summary.json").read_text())
    by_arm: dict[str, list[dict]] = {}
    for r in pq.read_table(folder / "runs.parquet").to_pylist():
        by_arm.setdefault(r["arm"], []).append(r)
    return s, by_arm


def one(folder: Path) -> None:
    s, by_arm = load(folder)
    q = by_arm["quatvo"]
    print(f"\n### {s['name']}: {s['encounters']} encounters ({s['redrawn']} draws redrawn), digest {s['digest'][:12]}")
    print("| arm | NMAC | NMAC risk ratio [95 %] | sphere LoS | avoidable NMAC | > 2 mode switches | quatvo / arm NMAC [95 %] |")
    print("|---|---|---|---|---|---|---|")
    for arm, a in s["arms"].items():
        rr = a["nmac_risk_ratio"]
        ci = a["nmac_risk_ratio_ci95"]
        if arm == "none":
            rs = "–"
        elif a["nmac"] == 0 or rr is None:
            rs = f"< {ci[1]:.4f}"
        else:
            rs = f"{rr:.4f} [{ci[0]:.4f}, {ci[1]:.4f}]"
        mine = by_arm.get(arm, [])
        avoidable = sum(1 for r in mine if r["nmac"] and r["avoidable"])
        chatter = sum(1 for r in mine if (r["mode_switches"] or 0) > 2)
        if arm in BASELINES:
            x, y = sum(r["nmac"] for r in q), sum(r["nmac"] for r in mine)
            v, lo, hi = ratio_ci(x, y)
            vs = f"{x}/{y}: {v:.3f} [{lo:.3f}, {hi:.3f}]" if y else f"{x}/0"
        else:
            vs = ""
        print(f"| {arm} | {a['nmac']} | {rs} | {a['los']} | {avoidable} | {chatter} | {vs} |")


# The ownship's speed in every campaign base (`[goal] speed_m_s`), m/s.
OWN_SPEED_M_S = 40.0


def closing_m_s(r: dict) -> float:
    """The drawn closing speed of a row, m/s: the ownship level at
    OWN_SPEED_M_S, the intruder at its drawn speed, course (relative to the
    ownship's) and climb."""
    s, a = r["drawn_intruder_speed_m_s"], r["drawn_approach_angle_rad"]
    c = r["drawn_intruder_climb_m_s"]
    return math.sqrt(OWN_SPEED_M_S**2 + s * s - 2 * OWN_SPEED_M_S * s * math.cos(a) + c * c)


def quantile(xs: list[float], q: float) -> float:
    """The q quantile, linear between order statistics (numpy's default)."""
    xs = sorted(xs)
    if not xs:
        return float("nan")
    k = (len(xs) - 1) * q
    lo = math.floor(k)
    hi = min(lo + 1, len(xs) - 1)
    return xs[lo] + (xs[hi] - xs[lo]) * (k - lo)


def slow(folder: Path, below_m_s: float) -> None:
    _, by_arm = load(folder)
    print(f"\nclosing below {below_m_s:g} m/s:")
    print("| arm | encounters | > 2 mode switches (most) | NMAC | avoidable NMAC | sphere LoS | all: mean / p95 extra time (s) |")
    print("|---|---|---|---|---|---|---|")
    for arm, rows in sorted(by_arm.items()):
        sub = [r for r in rows if closing_m_s(r) < below_m_s]
        sw = [r["mode_switches"] or 0 for r in sub]
        nmac = sum(1 for r in sub if r["nmac"])
        avoidable = sum(1 for r in sub if r["nmac"] and r["avoidable"])
        los = sum(1 for r in sub if r["los"])
        extra = [r["extra_time_s"] for r in rows if r["extra_time_s"] is not None]
        mean = sum(extra) / len(extra) if extra else float("nan")
        chatter = sum(1 for x in sw if x > 2)
        print(f"| {arm} | {len(sub)} | {chatter} ({max(sw, default=0)}) | {nmac} | {avoidable} | {los} | {mean:.2f} / {quantile(extra, 0.95):.2f} |")


def main() -> None:
    args = sys.argv[1:]
    below = None
    if args[:1] == ["--closing-below"]:
        if len(args) < 2:
            sys.exit("--closing-below needs a speed, m/s")
        try:
            below = float(args[1])
        except ValueError:
            sys.exit(f"--closing-below: `{args[1]}` is not a speed in m/s")
        if not (0.0 < below < 1e4):
            sys.exit(f"--closing-below: {below} m/s is outside (0, 10^4)")
        args = args[2:]
    for d in args:
        one(Path(d))
        if below is not None:
            slow(Path(d), below)


if __name__ == "__main__":
    main()
