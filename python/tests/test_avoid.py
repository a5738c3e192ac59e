"""quatvo.avoid against independent oracles: the head-on turn 2·asin(r/d)
(the geometry of eq. 11: the relative velocity turns by α/2), and VO
membership (eq. 14) computed here in numpy for random encounters."""

from __future__ import annotations

import numpy as np
import pytest

import quatvo


def in_vo(p_own, v, p_obs, v_obs, r):
    """Eq. 14 by hand: the relative velocity points into the cone of
    half-angle asin(r/d) around the line of sight, towards the intruder."""
    los = p_obs - p_own
    d = np.linalg.norm(los)
    rel = v - v_obs
    s = np.linalg.norm(rel)
    if s == 0.0:
        return False
    cos = np.dot(rel, los) / (s * d)
    return cos > np.cos(np.arcsin(r / d))


def test_paper_head_on_turns_by_twice_the_half_angle():
    a = quatvo.avoid([0, 0, 0], [40, 0, 0], [[1000, 0, 0]], [[-40, 0, 0]], 100.0)
    assert a.outcome == "free" and a.source == "configured"
    assert abs(abs(a.alpha_rad) - 2 * np.arcsin(0.1)) < 1e-9
    assert abs(np.linalg.norm(a.velocity_n) - 40.0) < 1e-9


def test_nothing_ahead_is_clear_and_keeps_the_velocity():
    a = quatvo.avoid([0, 0, 0], [40, 0, 0], np.zeros((0, 3)), np.zeros((0, 3)), 100.0)
    assert a.outcome == "clear"
    assert np.array_equal(a.velocity_n, [40.0, 0.0, 0.0])


def random_encounter(rng, n):
    p_own = rng.uniform(-100, 100, 3)
    v_own = rng.uniform(-40, 40, 3)
    v_own *= 40.0 / np.linalg.norm(v_own)
    # Intruders 400–2000 m away, ahead-ish, closing.
    dirs = rng.normal(size=(n, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    p_obs = p_own + dirs * rng.uniform(400, 2000, (n, 1))
    v_obs = rng.uniform(-30, 30, (n, 3))
    r = rng.uniform(50, 150, n)
    return p_own, v_own, p_obs, v_obs, r


def test_a_free_velocity_lies_outside_every_cone_by_eq_14():
    rng = np.random.default_rng(20261215)
    free = 0
    for _ in range(300):
        n = int(rng.integers(1, 8))
        p_own, v_own, p_obs, v_obs, r = random_encounter(rng, n)
        a = quatvo.avoid(p_own, v_own, p_obs, v_obs, r)
        assert np.all(np.isfinite(a.velocity_n))
        assert abs(np.linalg.norm(a.velocity_n) - 40.0) < 1e-6
        if a.outcome in ("free", "clear"):
            free += 1
            for i in range(n):
                # Strictly outside, up to the geometry's tie tolerance.
                rel = a.velocity_n - v_obs[i]
                los = p_obs[i] - p_own
                margin = np.arccos(np.clip(np.dot(rel, los) / (np.linalg.norm(rel) * np.linalg.norm(los)), -1, 1)) - np.arcsin(r[i] / np.linalg.norm(los))
                assert margin > -1e-7, (i, margin)
        else:
            assert a.outcome == "least_bad" and a.time_to_conflict_s > 0
    assert free > 200


def test_the_order_of_the_intruders_does_not_change_the_decision():
    rng = np.random.default_rng(7)
    for _ in range(50):
        p_own, v_own, p_obs, v_obs, r = random_encounter(rng, 6)
        a = quatvo.avoid(p_own, v_own, p_obs, v_obs, r)
        perm = rng.permutation(6)
        b = quatvo.avoid(p_own, v_own, p_obs[perm], v_obs[perm], r[perm])
        assert np.array_equal(a.velocity_n, b.velocity_n)
        assert a.outcome == b.outcome


@pytest.mark.parametrize(
    "args, match",
    [
        (([0, 0], [40, 0, 0], [[1000, 0, 0]], [[-40, 0, 0]], 100.0), "p_own_n"),
        (([0, 0, 0], [40, 0, 0], [[1000, 0]], [[-40, 0, 0]], 100.0), "p_intruders_n"),
        (([0, 0, 0], [40, 0, 0], [[1000, 0, 0]], [[-40, 0, 0]], [100.0, 50.0]), "protected_radius_m"),
        (([0, 0, float("nan")], [40, 0, 0], [[1000, 0, 0]], [[-40, 0, 0]], 100.0), "p_n"),
        (([0, 0, 0], [0, 0, 0], [[1000, 0, 0]], [[-40, 0, 0]], 100.0), "zero"),
        (([0, 0, 0], [40, 0, 0], [[50, 0, 0]], [[-40, 0, 0]], 100.0), "conflict"),
    ],
)
def test_bad_arguments_raise_value_errors_that_name_them(args, match):
    with pytest.raises(ValueError, match=match):
        quatvo.avoid(*args)


def test_more_intruders_than_one_decision_takes_are_refused():
    n = quatvo.MAX_INTRUDERS + 1
    p = np.column_stack([np.full(n, 1000.0), np.arange(n) * 300.0, np.zeros(n)])
    with pytest.raises(ValueError, match="at most"):
        quatvo.avoid([0, 0, 0], [40, 0, 0], p, np.zeros((n, 3)), 100.0)


def test_complex_masked_and_empty_arguments_are_refused():
    # Before: complex values lost their imaginary part, masked arrays their
    # mask, and planes_deg=[] was accepted though the command line refuses it.
    own_p, own_v = np.zeros(3), np.array([40.0, 0.0, 0.0])
    p, v = np.array([[1000.0, 0.0, 0.0]]), np.array([[-20.0, 0.0, 0.0]])
    with pytest.raises(TypeError, match="complex"):
        quatvo.avoid(own_p, own_v.astype(complex) + 1j, p, v, 100.0)
    masked = np.ma.masked_array(p, mask=[[True, False, False]])
    with pytest.raises(TypeError, match="masked"):
        quatvo.avoid(own_p, own_v, masked, v, 100.0)
    with pytest.raises(ValueError, match="planes_deg"):
        quatvo.avoid(own_p, own_v, p, v, 100.0, planes_deg=[])


def test_an_s_frame_is_used_as_given_and_a_bad_one_is_named():
    """The oracle is the wings-level frame itself: passed explicitly it
    gives the default's decision bit for bit; a frame rolled 90° about the
    velocity swaps the planes' axes, so δ = 0 then turns in the vertical.
    A frame that is not orthonormal along the velocity is refused."""
    p, v = [0.0, 0.0, -100.0], [40.0, 0.0, 0.0]
    pi, vi = [[1200.0, 0.0, -100.0]], [[-40.0, 0.0, 0.0]]
    level = np.eye(3)  # x_s north (along v), y_s east, z_s down
    a = quatvo.avoid(p, v, pi, vi, 100.0, planes_deg=[0.0], refine=False)
    b = quatvo.avoid(p, v, pi, vi, 100.0, planes_deg=[0.0], refine=False, s_frame_n=level)
    assert np.array_equal(a.velocity_n, b.velocity_n) and a.alpha_rad == b.alpha_rad
    assert abs(a.velocity_n[2]) < 1e-9 and abs(a.velocity_n[1]) > 1.0, "δ = 0 is horizontal"
    rolled = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
    c = quatvo.avoid(p, v, pi, vi, 100.0, planes_deg=[0.0], refine=False, s_frame_n=rolled)
    assert abs(c.velocity_n[1]) < 1e-9 and abs(c.velocity_n[2]) > 1.0, "rolled: δ = 0 is vertical"
    with pytest.raises(ValueError, match="s_frame_n"):
        quatvo.avoid(p, v, pi, vi, 100.0, s_frame_n=2 * level)
    with pytest.raises(ValueError, match="s_frame_n"):
        quatvo.avoid(p, v, pi, vi, 100.0, s_frame_n=np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]))
    with pytest.raises(ValueError, match="not both"):
        quatvo.avoid(p, v, pi, vi, 100.0, planes_deg=[0.0], planes_rad=[0.0])


def sinks_past(floor_z, horizon_s, p_z, v):
    """Whether the straight path from NED z `p_z` at `v` goes lower than
    the floor within the horizon, on 1,000 samples (D58's definition)."""
    t = np.linspace(0.0, horizon_s, 1001)[1:]
    return bool(np.any(p_z + v[2] * t > max(floor_z, p_z)))


def test_a_floor_keeps_the_choice_from_reaching_it_by_its_sampled_path():
    # Descending at about 24 degrees, an intruder head-on whose CPA, 20 s
    # ahead on the straight path, is 20 m above it: without a floor the
    # choice still descends steeply; a floor 60 m below (2.4 m/s allowed
    # over 25 s) holds it to that.
    p_own, v_own = np.array([0.0, 0.0, -100.0]), np.array([36.7, 0.0, 16.3])
    p_obs, v_obs = np.array([[1534.0, 0.0, 206.0]]), np.array([[-40.0, 0.0, 0.0]])
    assert in_vo(p_own, v_own, p_obs[0], v_obs[0], 100.0)
    free = quatvo.avoid(p_own, v_own, p_obs, v_obs, 100.0)
    assert free.outcome == "free"
    assert sinks_past(-40.0, 25.0, -100.0, free.velocity_n)
    a = quatvo.avoid(p_own, v_own, p_obs, v_obs, 100.0, floor_z_n_m=-40.0, floor_horizon_s=25.0)
    assert a.outcome == "free"
    assert not sinks_past(-40.0, 25.0 * (1 - 1e-6), -100.0, a.velocity_n)
    assert not in_vo(p_own, a.velocity_n, p_obs[0], v_obs[0], 100.0)
    assert abs(np.linalg.norm(a.velocity_n) - np.linalg.norm(v_own)) < 1e-9


@pytest.mark.parametrize("kw, name", [
    ({"floor_z_n_m": float("nan")}, "floor_z_n_m"),
    ({"floor_z_n_m": 0.0, "floor_horizon_s": 0.0}, "floor_horizon_s"),
    ({"floor_z_n_m": 0.0, "floor_horizon_s": float("inf")}, "floor_horizon_s"),
])
def test_a_bad_floor_is_refused_by_name(kw, name):
    with pytest.raises(ValueError, match=name):
        quatvo.avoid([0, 0, 0], [40, 0, 0], [[1000, 0, 0]], [[-40, 0, 0]], 100.0, **kw)
