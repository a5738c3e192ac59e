"""quatvo.read_daa against the format's own definition: the Euclidean
sample parsed here with DAIDALUS's units (nmi, ft, knot, fpm) and frame
(x east, y north, z up), turned into NED by hand."""

from __future__ import annotations

import re

import numpy as np
import pytest

import quatvo
from conftest import SCENARIOS

NMI, FT, KNOT, FPM = 1852.0, 0.3048, 1852.0 / 3600.0, 0.3048 / 60.0


def _by_hand(path):
    lines = [l for l in path.read_text().splitlines() if l.strip() and not l.startswith("#")]
    cells = [[c for c in re.split(r"[,\s]+", l.strip()) if c] for l in lines]
    header, units, rows = cells[0], cells[1], cells[2:]
    assert header == ["NAME", "sx", "sy", "sz", "vx", "vy", "vz", "time"]
    assert units == ["[none]", "[nmi]", "[nmi]", "[ft]", "[knot]", "[knot]", "[fpm]", "[s]"]
    out = {k: [] for k in ("name", "t_s", "x_n_m", "y_n_m", "z_n_m", "vx_n_m_s", "vy_n_m_s", "vz_n_m_s")}
    for r in rows:
        sx, sy, sz, vx, vy, vz, t = map(float, r[1:])
        out["name"].append(r[0])
        out["t_s"].append(t)
        out["x_n_m"].append(sy * NMI)
        out["y_n_m"].append(sx * NMI)
        out["z_n_m"].append(-sz * FT)
        out["vx_n_m_s"].append(vy * KNOT)
        out["vy_n_m_s"].append(vx * KNOT)
        out["vz_n_m_s"].append(-vz * FPM)
    return out


def test_read_daa_is_the_euclidean_files_states_in_ned_by_hand():
    path = SCENARIOS / "daa" / "head-on-turning.daa"
    got = quatvo.read_daa(str(path))
    want = _by_hand(path)
    assert got["name"] == want["name"] and got["origin"] is None
    for k in want:
        if k != "name":
            np.testing.assert_allclose(got[k], want[k], rtol=1e-12, atol=1e-9, err_msg=k)


def test_read_daa_gives_a_geodetic_files_origin_and_names_a_bad_line(tmp_path):
    g = quatvo.read_daa(str(SCENARIOS / "daa" / "crossing-geodetic.daa"))
    assert g["origin"] is not None and abs(g["origin"]["lat_deg"] - 37.1) < 0.1
    assert np.all(np.isfinite(g["x_n_m"]))
    bad = tmp_path / "bad.daa"
    text = (SCENARIOS / "daa" / "head-on-turning.daa").read_text().splitlines()
    text[-1] = re.sub(r"[^,\s]+$", "x", text[-1])
    bad.write_text("\n".join(text) + "\n")
    with pytest.raises(ValueError, match="bad.daa"):
        quatvo.read_daa(str(bad))


def test_write_daa_round_trips_the_shipped_files_states(tmp_path):
    """The oracle is the shipped file's own states (read_daa, checked above
    against the format by hand): written and read back, every state agrees
    to the written 4 decimals; a bad column raises naming it."""
    import numpy as np

    src = quatvo.read_daa(str(SCENARIOS / "daa" / "head-on-turning.daa"))
    quatvo.write_daa(str(tmp_path / "out.daa"), src)
    back = quatvo.read_daa(str(tmp_path / "out.daa"))
    assert back["name"] == src["name"] and back["origin"] is None
    for k in ("t_s", "x_n_m", "y_n_m", "z_n_m", "vx_n_m_s", "vy_n_m_s", "vz_n_m_s"):
        assert np.max(np.abs(back[k] - src[k])) <= 5e-5, k
    bad = dict(src, vz_n_m_s=list(src["vz_n_m_s"][:-1]))
    with pytest.raises(ValueError, match="`vz_n_m_s` has"):
        quatvo.write_daa(str(tmp_path / "bad.daa"), bad)
    nan = dict(src, x_n_m=[float("nan")] * len(src["name"]))
    with pytest.raises(ValueError, match=r"`x_n_m\[0\]`"):
        quatvo.write_daa(str(tmp_path / "bad.daa"), nan)
    assert not (tmp_path / "bad.daa").exists()
