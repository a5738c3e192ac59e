"""The airspace peer bench (issue 23): the same traffic flown by BlueSky
1.1.1 (headless, point-mass, DT 0.05 s, state-based detection, RESO MVP
heading-only) and by quatvo (6-DOF plant at 10 ms, each arm), with both
wall times and both counts of losses of separation per flight hour.

The traffic: N aircraft at one level (100 m, 328 ft), placed uniformly in
a square of √N km a side (one per km²), tracks uniform, 40 m/s, each flying
straight on towards a point beyond where it can get in the duration. The
separation is the NMAC cylinder (152.4 m, ±30.48 m: ZONER 0.0823 nm,
ZONEDH 100 ft); the look-ahead is quatvo's guidance look-ahead, 25 s
(DTLOOK 25). BlueSky flies an EC35 asked for 40 m/s CAS; the speed it
holds is read back and reported. A loss is counted when a pair enters the
cylinder (BlueSky: a new pair in `lospairs_unique` after a step).

    python python/bench/peer.py [--n 100 1000] [--duration 300] \\
        [--quatvo target/release/quatvo] [--threads 2]

Prints a markdown table (docs/airspace.md). Needs bluesky-simulator (the
test extra).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
SPEED_M_S = 40.0
HEIGHT_M = 100.0
RADIUS_M = 152.4
HALF_HEIGHT_M = 30.48
LOOK_AHEAD_S = 25.0
SEED = 20261220


def traffic(n: int, duration_s: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Starts (north, east, m), tracks (rad) and the sector's half side."""
    rng = np.random.default_rng(SEED + n)
    half = 500.0 * math.sqrt(n)
    starts = rng.uniform(-half, half, size=(n, 2))
    tracks = rng.uniform(0.0, 2 * math.pi, size=n)
    reach = SPEED_M_S * (duration_s + 120.0)
    return starts, tracks, half + reach + 1000.0


def fly_bluesky(n: int, duration_s: float, workdir: str) -> dict:
    import bluesky as bs
    from bluesky.simulation import ScreenIO

    class Quiet(ScreenIO):
        def echo(self, *args, **kwargs):
            pass

    starts, tracks, _ = traffic(n, duration_s)
    with contextlib.redirect_stdout(io.StringIO()):
        bs.init(mode="sim", detached=True, workdir=workdir)
        bs.scr = Quiet()
        for cmd in ["DT 0.05", "ASAS ON", "RESO MVP", "RMETHH HDG",
                    f"ZONER {RADIUS_M / 1852.0:.7f}", f"ZONEDH {HALF_HEIGHT_M / 0.3048:.4f}",
                    f"DTLOOK {LOOK_AHEAD_S}"]:
            bs.stack.stack(cmd)
        bs.stack.process()
        lat0, lon0, r = 52.0, 4.0, 6371000.0
        for k, ((north, east), trk) in enumerate(zip(starts, tracks)):
            lat = lat0 + math.degrees(north / r)
            lon = lon0 + math.degrees(east / (r * math.cos(math.radians(lat0))))
            bs.stack.stack(f"CRE A{k} EC35 {lat:.8f} {lon:.8f} {math.degrees(trk):.6f} "
                           f"{HEIGHT_M / 0.3048:.3f} {SPEED_M_S / 0.514444:.6f}")
        bs.stack.process()
        steps = int(round(duration_s / 0.05))
        seen: set = set()
        losses = 0
        start = time.perf_counter()
        bs.sim.step()
        speeds = np.array(bs.traf.tas)
        for _ in range(steps - 1):
            bs.sim.step()
            now = set(bs.traf.cd.lospairs_unique)
            losses += len(now - seen)
            seen = now
        wall = time.perf_counter() - start
    hours = n * duration_s / 3600.0
    return {"wall_s": wall, "los": losses, "flight_hours": hours,
            "speed_m_s": [float(speeds.min()), float(speeds.max())],
            "simulated_s": bs.sim.simt}


def airspace_toml(n: int, duration_s: float, arms: list[str]) -> str:
    starts, tracks, half = traffic(n, duration_s)
    reach = SPEED_M_S * (duration_s + 120.0)
    lines = [
        f'name = "peer-{n}"',
        f'description = "The peer bench\'s traffic: {n} aircraft (python/bench/peer.py)"',
        'base = "base.toml"',
        "arms = [" + ", ".join(f'"{a}"' for a in arms) + "]",
        "",
        "[traffic]",
        f"duration_s = {duration_s}",
        "flows = []",
        "spawn_clearance = \"separated\"",
        "",
        "[traffic.sector]",
        f"north_m = [{-half:.3f}, {half:.3f}]",
        f"east_m = [{-half:.3f}, {half:.3f}]",
        f"layers_m = [{HEIGHT_M}]",
        "",
    ]
    for (north, east), trk in zip(starts, tracks):
        dn, de = north + reach * math.cos(trk), east + reach * math.sin(trk)
        lines += [
            "[[traffic.spawns]]",
            "t_s = 0.0",
            f"origin_n_m = [{north:.6f}, {east:.6f}, {-HEIGHT_M}]",
            f"destination_n_m = [{dn:.6f}, {de:.6f}, {-HEIGHT_M}]",
            f"speed_m_s = {SPEED_M_S}",
            "",
        ]
    return "\n".join(lines)


def fly_quatvo(n: int, duration_s: float, binary: str, threads: int, arms: list[str]) -> dict:
    """Each arm's wall time is the command's own `flown in X s` line."""
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        (d / "base.toml").write_bytes((ROOT / "scenarios" / "airspace" / "base.toml").read_bytes())
        (d / "peer.toml").write_text(airspace_toml(n, duration_s, arms))
        done = subprocess.run([binary, "airspace", str(d / "peer.toml"), "--out", str(d / "out"),
                               "--threads", str(threads)], check=True, capture_output=True, text=True)
        walls = {}
        for line in done.stderr.splitlines():
            if ": flown in " in line:
                head, tail = line.rsplit(": flown in ", 1)
                walls[head.split()[-1]] = float(tail.split()[0])
        s = json.loads((d / "out" / "summary.json").read_text())
        out = {}
        for arm in arms:
            a = s["densities"][0]["arms"][arm]
            out[arm] = {"los": a["los"], "flight_hours": a["flight_hours"], "wall_s": walls[arm],
                        "los_per_flight_hour_ci95": a["los_per_flight_hour_ci95"]}
        return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, nargs="+", default=[100, 1000])
    ap.add_argument("--duration", type=float, default=300.0)
    ap.add_argument("--quatvo", default=str(ROOT / "target" / "release" / "quatvo"))
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--arms", nargs="+", default=["none", "quatvo", "mvp"])
    args = ap.parse_args()
    if len(args.n) == 1:
        n = args.n[0]
        with tempfile.TemporaryDirectory() as w:
            b = fly_bluesky(n, args.duration, w)
        q = fly_quatvo(n, args.duration, args.quatvo, args.threads, args.arms)
        print(json.dumps({"n": n, "bluesky": b, "quatvo": q}), flush=True)
        return
    # BlueSky initialises once per process: one process per size.
    rows = []
    for n in args.n:
        done = subprocess.run(
            [sys.executable, __file__, "--n", str(n), "--duration", str(args.duration),
             "--quatvo", args.quatvo, "--threads", str(args.threads), "--arms", *args.arms],
            check=True, capture_output=True, text=True)
        r = json.loads(done.stdout.strip().splitlines()[-1])
        rows.append((n, r["bluesky"], r["quatvo"]))
        print(json.dumps(r), flush=True)
    print()
    print(f"| aircraft | simulator | arm | wall s | × real time | LoS | LoS / flight h |")
    print("|---|---|---|---|---|---|---|")
    for n, b, q in rows:
        print(f"| {n} | BlueSky 1.1.1 (DT 0.05 s) | MVP | {b['wall_s']:.1f} | "
              f"{args.duration / b['wall_s']:.1f} | {b['los']} | {b['los'] / b['flight_hours']:.2f} |")
        for arm, a in q.items():
            print(f"| {n} | quatvo (6-DOF, 10 ms) | {arm} | {a['wall_s']:.1f} | "
                  f"{args.duration / a['wall_s']:.1f} | {a['los']} | "
                  f"{a['los'] / a['flight_hours']:.2f} |")


if __name__ == "__main__":
    main()
