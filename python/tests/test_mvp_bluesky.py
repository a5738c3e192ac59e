"""quatvo's MVP against its oracle, TU Delft's BlueSky 1.1.1 (headless).

For 200 seeded pairs of aircraft, BlueSky's own state-based detection and
MVP resolution (``ASAS ON``, ``RESO MVP``) run on the traffic, and
``quatvo.mvp`` is given the same relative geometry: the bearing and range
BlueSky's geodesy (``kwikqdrdist``) reports, the ground velocities and
vertical rates of its traffic arrays, its zone (``rpz``, ``hpz``), its
look-ahead and its resolution margin (``RFACH``). Each aircraft of each
pair resolves its own conflict, so 400 resolutions are compared.

Settings: horizontal resolutions (BlueSky's default), first heading-only
(``RMETHH HDG``, what the campaigns' ``mvp`` arm flies), then speed and
heading together (``RMETHH BOTH``), whose speed BlueSky caps to the type's
envelope (an EC35, −20 to 71.95 m/s, read back from BlueSky, so the cap
is applied to quatvo's speed before comparing). No priority rules.

Tolerance: 1e-6 degrees of track and 1e-6 m/s of speed. The two compute
the same closed forms from the same numbers in a different order, so they
agree to round-off; a wrong sign, side, factor or time differs by far more.
"""

from __future__ import annotations

import contextlib
import io

import bluesky as bs  # the oracle, pinned in requirements.lock
import numpy as np
import pytest

import quatvo

PAIRS = 200
SEED = 20261219
RADIUS_NM = 0.054  # 100.0 m
HALF_HEIGHT_FT = 328.0  # 100.0 m
LOOK_AHEAD_S = 120.0
ALT_FT = 1000.0


@pytest.fixture(scope="module")
def sky(tmp_path_factory):
    """BlueSky, headless, quiet, with its data cache in a temporary folder."""
    from bluesky.simulation import ScreenIO

    class Quiet(ScreenIO):
        def echo(self, *args, **kwargs):
            pass

    with contextlib.redirect_stdout(io.StringIO()):
        bs.init(mode="sim", detached=True, workdir=str(tmp_path_factory.mktemp("bluesky")))
        bs.scr = Quiet()
        for cmd in [
            "DT 0.05",
            "ASAS ON",
            "RESO MVP",
            f"ZONER {RADIUS_NM}",
            f"ZONEDH {HALF_HEIGHT_FT}",
            f"DTLOOK {LOOK_AHEAD_S}",
            "RFACH 1.05",
        ]:
            bs.stack.stack(cmd)
        bs.stack.process()
        _create_pairs()
    return bs


def _ned_to_latlon(lat0, lon0, north_m, east_m):
    """A small offset on a sphere; BlueSky's geodesy then reports the
    bearing and range quatvo is given, so this need not be exact."""
    r = 6371000.0
    lat = lat0 + np.degrees(north_m / r)
    lon = lon0 + np.degrees(east_m / (r * np.cos(np.radians(lat0))))
    return lat, lon


def _create_pairs():
    """Pair k near latitude 40 + 0.2 k (pairs 20 km apart never interact):
    an ownship at a random track and speed, and an intruder placed so that
    the straight lines pass at a drawn miss (0 to 1.2 R: most in conflict,
    some not) after a drawn time (15–130 s), with drawn vertical offsets
    and rates (some outside the zone's height)."""
    rng = np.random.default_rng(SEED)
    r_m = RADIUS_NM * 1852.0
    for k in range(PAIRS):
        lat0, lon0 = 40.0 + 0.2 * k, 4.0
        trk_o, trk_i = rng.uniform(0, 360, 2)
        v_o, v_i = rng.uniform(20.0, 60.0, 2)
        t_cpa = rng.uniform(15.0, 130.0)
        miss = rng.uniform(0.0, 1.2) * r_m * (0 if k % 25 == 0 else 1)
        vo = v_o * np.array([np.cos(np.radians(trk_o)), np.sin(np.radians(trk_o))])
        vi = v_i * np.array([np.cos(np.radians(trk_i)), np.sin(np.radians(trk_i))])
        w = vi - vo
        side = np.array([-w[1], w[0]]) / np.linalg.norm(w)
        p = side * miss * rng.choice([-1.0, 1.0]) - w * t_cpa
        lat1, lon1 = _ned_to_latlon(lat0, lon0, p[0], p[1])
        dh_ft = rng.uniform(-400.0, 400.0)
        # CAS in knots at 1,000 ft; the speed flown is read back.
        bs.stack.stack(f"CRE O{k} EC35 {lat0} {lon0} {trk_o} {ALT_FT} {v_o / 0.514444:.6f}")
        bs.stack.stack(f"CRE I{k} EC35 {lat1} {lon1} {trk_i} {ALT_FT + dh_ft} {v_i / 0.514444:.6f}")
    bs.stack.process()
    rates = rng.uniform(-3.0, 3.0, 2 * PAIRS) * (rng.uniform(size=2 * PAIRS) < 0.3)
    for k in range(PAIRS):
        for j, name in enumerate([f"O{k}", f"I{k}"]):
            bs.traf.vs[bs.traf.id.index(name)] = rates[2 * k + j]


def _resolve(method):
    """BlueSky's detection and resolution on the current traffic."""
    bs.stack.stack(f"RMETHH {method}")
    bs.stack.process()
    bs.traf.cd.update(bs.traf, bs.traf)
    bs.traf.cr.update(bs.traf.cd, bs.traf, bs.traf)
    return bs.traf.cr.trk.copy(), bs.traf.cr.tas.copy(), bs.traf.cd.inconf.copy()


def _quatvo(i, j):
    """quatvo's MVP for aircraft i against j, from BlueSky's numbers."""
    from bluesky.tools import geo

    t = bs.traf
    qdr, dist_nm = geo.kwikqdrdist(t.lat[i], t.lon[i], t.lat[j], t.lon[j])
    d = dist_nm * 1852.0
    rel = np.array([d * np.cos(np.radians(qdr)), d * np.sin(np.radians(qdr)), -(t.alt[j] - t.alt[i])])

    def v(k):
        return np.array([t.gsnorth[k], t.gseast[k], -t.vs[k]])

    cd, cr = t.cd, t.cr
    return quatvo.mvp(
        np.zeros(3),
        v(i),
        rel,
        v(j),
        max(cd.rpz[i], cd.rpz[j]),
        max(cd.hpz[i], cd.hpz[j]),
        look_ahead_s=float(cd.dtlookahead[i]),
        margin=float(cr.resofach),
    )


def _pairs():
    t = bs.traf
    for k in range(PAIRS):
        o, i = t.id.index(f"O{k}"), t.id.index(f"I{k}")
        yield o, i
        yield i, o


def _track_deg(v_n):
    return np.degrees(np.arctan2(v_n[1], v_n[0])) % 360.0


def _angle_diff(a, b):
    return abs((a - b + 180.0) % 360.0 - 180.0)


def test_mvp_heading_resolutions_match_bluesky_for_400_resolutions(sky):
    trk, _, inconf = _resolve("HDG")
    compared = in_conflict = 0
    for i, j in _pairs():
        ours = _quatvo(i, j)
        assert (ours.conflicts > 0) == bool(inconf[i]), f"detection of {bs.traf.id[i]}"
        in_conflict += ours.conflicts
        got = _track_deg(ours.heading_only_n)
        assert _angle_diff(got, trk[i]) < 1e-6, f"{bs.traf.id[i]}: {got} against BlueSky's {trk[i]}"
        assert abs(np.hypot(*ours.heading_only_n[:2]) - bs.traf.gs[i]) < 1e-9
        compared += 1
    assert compared == 2 * PAIRS
    # At least 200 resolutions of a conflict, and some states without one:
    # both sides of the detection are tested.
    assert 200 <= in_conflict < compared


def test_mvp_speed_and_heading_resolutions_match_bluesky(sky):
    trk, tas, _ = _resolve("BOTH")
    perf = bs.traf.perf
    changed = 0
    for i, j in _pairs():
        ours = _quatvo(i, j)
        gs = np.clip(np.hypot(*ours.velocity_n[:2]), perf.vmin[i], perf.vmax[i])
        assert _angle_diff(_track_deg(ours.velocity_n), trk[i]) < 1e-6, bs.traf.id[i]
        assert abs(gs - tas[i]) < 1e-6, f"{bs.traf.id[i]}: {gs} against BlueSky's {tas[i]}"
        changed += abs(gs - bs.traf.gs[i]) > 0.1
    assert changed > 100, "the speed part is exercised"
