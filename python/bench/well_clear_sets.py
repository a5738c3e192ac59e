"""The well-clear sets' table (issue 22 §1 and §3, docs/safety.md): for each
campaign folder, every arm's losses of DO-365 well clear and NMACs with
their risk ratios against no avoidance (from summary.json), and
`quatvo-well-clear`'s losses of well clear against each other arm's on the
same encounters, as a ratio with the exact conditional interval of
harder_sets.py. Also the mean and p95 extra time, the alert rate and the
share of encounters with more than 2 mode switches; and, for
`quatvo-well-clear`'s losses, the closing speed at the CPA as drawn.

    python python/bench/well_clear_sets.py [--mine ARM] DIR [DIR ...]

`--mine` names the arm the ratios are taken for (default
`quatvo-well-clear`; `quatvo-well-clear-resume` for D54's).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from harder_sets import load, ratio_ci

MINE = "quatvo-well-clear"


def cell(count: int, ratio: float | None, ci: list[float] | None) -> str:
    """A count with its risk ratio and interval, or its upper bound (the
    `none` arm, the reference, has neither)."""
    if ci is None:
        return f"{count}"
    if count == 0 or ratio is None:
        return f"0, < {ci[1]:.4f}"
    return f"{count}, {ratio:.4f} [{ci[0]:.4f}, {ci[1]:.4f}]"


def closing_m_s(r: dict) -> float:
    """The drawn horizontal closing speed at the CPA against the ownship's
    40 m/s (the base's), from the approach angle and intruder speed."""
    a, v = r["drawn_approach_angle_rad"], r["drawn_intruder_speed_m_s"]
    return math.hypot(40.0 - v * math.cos(a), v * math.sin(a))


def one(folder: Path, mine_arm: str = MINE) -> None:
    s, by_arm = load(folder)
    if mine_arm not in by_arm:
        sys.exit(f"{folder}: no arm `{mine_arm}` (arms: {', '.join(by_arm)})")
    mine = by_arm[mine_arm]
    print(
        f"\n### {s['name']}: {s['encounters']} encounters "
        f"({s['redrawn']} draws redrawn), digest {s['digest'][:12]}"
    )
    print(
        "| arm | LoWC, risk ratio [95 %] | NMAC, risk ratio [95 %] "
        f"| {mine_arm} / arm LoWC [95 %] | alert rate | mean / p95 extra time (s) "
        "| > 2 mode switches |"
    )
    print("|---|---|---|---|---|---|---|")
    x = sum(r["lowc"] for r in mine)
    for arm, a in s["arms"].items():
        lowc = cell(a["lowc"], a["lowc_risk_ratio"], a["lowc_risk_ratio_ci95"])
        nmac = cell(a["nmac"], a["nmac_risk_ratio"], a["nmac_risk_ratio_ci95"])
        theirs = by_arm.get(arm, [])
        if arm not in (mine_arm, "none"):
            y = sum(r["lowc"] for r in theirs)
            v, lo, hi = ratio_ci(x, y)
            vs = f"{x}/{y}: {v:.3f} [{lo:.3f}, {hi:.3f}]" if y else f"{x}/0"
        else:
            vs = ""
        chatter = sum(1 for r in theirs if (r["mode_switches"] or 0) > 2)
        print(
            f"| {arm} | {lowc} | {nmac} | {vs} | {a['alert_rate']:.3f} "
            f"| {a['mean_extra_time_s']:.2f} / {a['p95_extra_time_s']:.2f} | {chatter} |"
        )
    lost = sorted(closing_m_s(r) for r in mine if r["lowc"])
    if lost:
        q = [lost[min(len(lost) - 1, int(p * len(lost)))] for p in (0.5, 0.9)]
        slow = sum(1 for c in lost if c < 40.0)
        print(
            f"\n{mine_arm}'s {len(lost)} losses of well clear: drawn closing speed "
            f"median {q[0]:.1f} m/s, p90 {q[1]:.1f} m/s, {slow} below 40 m/s."
        )


def main() -> None:
    args = sys.argv[1:]
    mine = MINE
    if args[:1] == ["--mine"]:
        if len(args) < 2:
            sys.exit("--mine needs an arm")
        mine, args = args[1], args[2:]
    for d in args:
        one(Path(d), mine)


if __name__ == "__main__":
    main()
