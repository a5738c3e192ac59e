"""``quatvo.avoid``: one avoidance decision against every intruder, the
geometry's entry point (``quatvo_geometry::avoid``) with numpy arrays."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

from . import _core

ArrayLike = npt.ArrayLike


@dataclass(frozen=True)
class Avoidance:
    """One avoidance decision.

    Attributes
    ----------
    velocity_n : numpy.ndarray, shape (3,)
        The avoidance velocity v_avo, n-frame (NED), m/s, at the ownship's
        speed.
    delta_rad : float
        The avoidance plane δ.
    alpha_rad : float
        The rotation α within it (eq. 22).
    outcome : {"clear", "free", "least_bad"}
        ``"clear"``: the velocity is outside every VO (keep it); ``"free"``:
        the smallest |α| outside every VO; ``"least_bad"``: no plane has a free
        α within ±α_max, so the candidate with the largest time to conflict.
    source : {"configured", "refined"} or None
        The plane set of a free choice.
    time_to_conflict_s : float or None
        Of a least-bad choice, s.
    """

    velocity_n: np.ndarray
    delta_rad: float
    alpha_rad: float
    outcome: str
    source: Optional[str] = None
    time_to_conflict_s: Optional[float] = None


def _real(name: str, a: ArrayLike) -> np.ndarray:
    """``a`` as float64, refusing what a plain conversion would change:
    complex values (their imaginary part would be dropped) and masked arrays
    (their mask would be dropped)."""
    if isinstance(a, np.ma.MaskedArray):
        raise TypeError(f"`{name}` must not be a masked array (its mask would be ignored)")
    if np.iscomplexobj(a):
        raise TypeError(f"`{name}` must be real, not complex")
    return np.asarray(a, dtype=np.float64)


def _rows(name: str, a: ArrayLike) -> np.ndarray:
    arr = _real(name, a)
    if arr.ndim == 1 and arr.size == 3:
        arr = arr.reshape(1, 3)
    if arr.size == 0:
        arr = arr.reshape(0, 3)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"`{name}` must have shape (N, 3) or (3,), got {arr.shape}")
    return arr


def avoid(
    p_own_n: ArrayLike,
    v_own_n: ArrayLike,
    p_intruders_n: ArrayLike,
    v_intruders_n: ArrayLike,
    protected_radius_m: Union[float, ArrayLike],
    *,
    planes_deg: Optional[Sequence[float]] = None,
    alpha_max_deg: float = 90.0,
    refine: bool = True,
    planes_rad: Optional[Sequence[float]] = None,
    alpha_max_rad: Optional[float] = None,
    s_frame_n: Optional[ArrayLike] = None,
    floor_z_n_m: Optional[float] = None,
    floor_horizon_s: float = 25.0,
) -> Avoidance:
    """The avoidance velocity of an ownship against every intruder.

    The geometry's entry point (``quatvo_geometry::avoid``): the VO of each
    intruder, the candidate planes, the smallest free turn.

    Parameters
    ----------
    p_own_n, v_own_n : array_like, shape (3,)
        The ownship's position (m) and velocity (m/s), NED.
    p_intruders_n, v_intruders_n : array_like, shape (N, 3) or (3,)
        The intruders' positions and velocities; at most
        :data:`quatvo.MAX_INTRUDERS`.
    protected_radius_m : float or array_like, shape (N,)
        r_ps (r_UAV + r_OBS), m: one for all, or one per intruder.
    planes_deg : sequence of float, optional
        The candidate planes δ; default the paper's, −90° to 90° in 45° steps.
    alpha_max_deg : float, default 90
        The turn limit α_max (Table 1).
    refine : bool, default True
        Try the refined plane set when no configured plane has a free α.
    planes_rad, alpha_max_rad : optional
        The same in radians, instead of the degrees (``math.radians`` is the
        conversion the scenario files use, so either gives the same bits).
    s_frame_n : array_like, shape (3, 3), optional
        The s-frame: rows x_s, y_s, z_s in the n-frame, x_s along ``v_own_n``
        (a policy's ``s_frame_n``, the frame the built-in decisions solve in);
        default the wings-level one.
    floor_z_n_m : float, optional
        A floor (NED z, m: the ground's z less the floor's height above it)
        that no candidate's straight path may reach within
        ``floor_horizon_s``, as a scenario's ``[terrain]`` gives the
        decision (docs/deviations.md D58); default none.
    floor_horizon_s : float, default 25
        That horizon, s (> 0).

    Returns
    -------
    Avoidance
        ``velocity_n``, ``delta_rad``, ``alpha_rad``, ``outcome`` and its
        details.

    Raises
    ------
    ValueError
        Naming the argument: a wrong shape, a non-finite value, a zero speed,
        no planes, too many intruders, an s-frame that is not orthonormal
        along the velocity, or an ownship already inside a protected sphere.
    TypeError
        For complex or masked arrays.
    """
    p_own = np.ascontiguousarray(_real("p_own_n", p_own_n)).reshape(-1)
    v_own = np.ascontiguousarray(_real("v_own_n", v_own_n)).reshape(-1)
    p_int = _rows("p_intruders_n", p_intruders_n)
    v_int = _rows("v_intruders_n", v_intruders_n)
    r = _real("protected_radius_m", protected_radius_m)
    if planes_deg is not None and planes_rad is not None:
        raise ValueError("give `planes_deg` or `planes_rad`, not both")
    if alpha_max_rad is not None and alpha_max_deg != 90.0:
        raise ValueError("give `alpha_max_deg` or `alpha_max_rad`, not both")
    planes = None
    if planes_deg is not None:
        planes = [math.radians(float(x)) for x in _real("planes_deg", planes_deg).reshape(-1)]
    elif planes_rad is not None:
        planes = [float(x) for x in _real("planes_rad", planes_rad).reshape(-1)]
    if planes is not None and len(planes) == 0:
        raise ValueError("`planes_deg` must list at least one plane (or be None)")
    alpha_max = math.radians(float(alpha_max_deg)) if alpha_max_rad is None else float(alpha_max_rad)
    frame = None if s_frame_n is None else np.ascontiguousarray(_rows("s_frame_n", s_frame_n))
    if r.ndim == 0:
        r = np.full(p_int.shape[0], float(r))
    d = _core.avoid(
        p_own,
        v_own,
        p_int,
        v_int,
        r.reshape(-1),
        planes,
        alpha_max,
        bool(refine),
        frame,
        None if floor_z_n_m is None else float(floor_z_n_m),
        float(floor_horizon_s),
    )
    return Avoidance(**d)


__all__ = ["Avoidance", "avoid"]
