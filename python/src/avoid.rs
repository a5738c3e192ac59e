//! `quatvo.avoid`'s native half: numpy arrays into
//! `quatvo_geometry::avoid`, the decision out as a dict.

use glam::DVec3;
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quatvo_geometry::{AvoidConfig, AvoidOutcome, Intruder, MAX_INTRUDERS, Ownship};

pub(crate) fn vec3(name: &str, a: &PyReadonlyArray1<'_, f64>) -> PyResult<DVec3> {
    let v = a.as_array();
    if v.len() != 3 {
        return Err(PyValueError::new_err(format!(
            "`{name}` must have 3 elements (north, east, down), got {}",
            v.len()
        )));
    }
    Ok(DVec3::new(v[0], v[1], v[2]))
}

/// The rows of an (N, 3) array as vectors.
pub(crate) fn rows3(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<DVec3>> {
    let a = a.as_array();
    if a.ncols() != 3 {
        return Err(PyValueError::new_err(format!(
            "`{name}` must have shape (N, 3), got (N, {})",
            a.ncols()
        )));
    }
    Ok(a.rows()
        .into_iter()
        .map(|r| DVec3::new(r[0], r[1], r[2]))
        .collect())
}

fn intruders(
    p: &PyReadonlyArray2<'_, f64>,
    v: &PyReadonlyArray2<'_, f64>,
    r: &PyReadonlyArray1<'_, f64>,
) -> PyResult<Vec<Intruder>> {
    let (p, v, r) = (p.as_array(), v.as_array(), r.as_array());
    let n = p.nrows();
    if p.ncols() != 3 || v.ncols() != 3 {
        return Err(PyValueError::new_err(
            "`p_intruders_n` and `v_intruders_n` must have shape (N, 3)",
        ));
    }
    if v.nrows() != n || r.len() != n {
        return Err(PyValueError::new_err(format!(
            "`p_intruders_n` has {n} rows, `v_intruders_n` {} and `protected_radius_m` {}: they must agree",
            v.nrows(),
            r.len()
        )));
    }
    if n > MAX_INTRUDERS {
        return Err(PyValueError::new_err(format!(
            "{n} intruders given; one decision takes at most {MAX_INTRUDERS}"
        )));
    }
    Ok((0..n)
        .map(|i| Intruder {
            p_n: DVec3::new(p[[i, 0]], p[[i, 1]], p[[i, 2]]),
            v_n: DVec3::new(v[[i, 0]], v[[i, 1]], v[[i, 2]]),
            protected_radius_m: r[i],
            volume: None,
        })
        .collect())
}

/// An s-frame given as rows x_s, y_s, z_s (n-frame): refused unless
/// orthonormal (to 10⁻⁹) with x_s along `v_n` (to 10⁻⁹ rad).
fn s_frame(a: &PyReadonlyArray2<'_, f64>, v_n: DVec3) -> PyResult<quatvo_geometry::SFrame> {
    let rows = rows3("s_frame_n", a)?;
    let [x, y, z] = rows.as_slice() else {
        return Err(PyValueError::new_err(format!(
            "`s_frame_n` must have shape (3, 3), got ({}, 3)",
            rows.len()
        )));
    };
    let unit = |w: DVec3| (w.length() - 1.0).abs() <= 1e-9;
    let orthogonal = x.dot(*y).abs() <= 1e-9 && x.dot(*z).abs() <= 1e-9 && y.dot(*z).abs() <= 1e-9;
    let along = v_n.normalize_or_zero().cross(*x).length() <= 1e-9 && v_n.dot(*x) > 0.0;
    if !(unit(*x) && unit(*y) && unit(*z) && orthogonal && along) {
        return Err(PyValueError::new_err(
            "`s_frame_n` must be orthonormal rows x_s, y_s, z_s with x_s along `v_own_n`",
        ));
    }
    Ok(quatvo_geometry::SFrame {
        x: *x,
        y: *y,
        z: *z,
    })
}

/// The floor of `floor_z_n_m` and `floor_horizon_s`, checked by
/// [`quatvo_geometry::Floor::validate`] with the Python names.
fn floor(z_n_m: Option<f64>, horizon_s: f64) -> PyResult<Option<quatvo_geometry::Floor>> {
    let Some(z_n_m) = z_n_m else {
        return Ok(None);
    };
    let f = quatvo_geometry::Floor { z_n_m, horizon_s };
    f.validate().map_err(|e| {
        let name = match e {
            quatvo_geometry::GeometryError::InvalidArgument {
                name: "floor.horizon_s",
                ..
            } => "floor_horizon_s",
            _ => "floor_z_n_m",
        };
        PyValueError::new_err(format!("`{name}`: {e}"))
    })?;
    Ok(Some(f))
}

/// One avoidance decision (the geometry's `avoid`): positions in m and
/// velocities in m/s in the n-frame (NED), radii in m, the planes and the
/// turn limit in radians; `s_frame_n` (rows x_s, y_s, z_s) the s-frame, or
/// `None` for the wings-level one. Returns `velocity_n` (m/s), `delta_rad`,
/// `alpha_rad`, `outcome` ("clear", "free" or "least_bad"), `source` (the
/// plane set of a free choice) and `time_to_conflict_s` (of a least-bad
/// one). `floor_z_n_m` (NED z, m) with `floor_horizon_s` (s) is a floor
/// no candidate may reach within the horizon (D58); `None`: none. Bad
/// arguments raise `ValueError` naming the argument.
#[pyfunction]
#[pyo3(signature = (p_own_n, v_own_n, p_intruders_n, v_intruders_n, protected_radius_m, planes_rad, alpha_max_rad, refine, s_frame_n=None, floor_z_n_m=None, floor_horizon_s=25.0))]
#[allow(clippy::too_many_arguments)]
pub fn avoid<'py>(
    py: Python<'py>,
    p_own_n: PyReadonlyArray1<'py, f64>,
    v_own_n: PyReadonlyArray1<'py, f64>,
    p_intruders_n: PyReadonlyArray2<'py, f64>,
    v_intruders_n: PyReadonlyArray2<'py, f64>,
    protected_radius_m: PyReadonlyArray1<'py, f64>,
    planes_rad: Option<Vec<f64>>,
    alpha_max_rad: f64,
    refine: bool,
    s_frame_n: Option<PyReadonlyArray2<'py, f64>>,
    floor_z_n_m: Option<f64>,
    floor_horizon_s: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let mut own = Ownship::new(vec3("p_own_n", &p_own_n)?, vec3("v_own_n", &v_own_n)?)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    if let Some(f) = &s_frame_n {
        own.frame = s_frame(f, own.v_n)?;
    }
    let list = intruders(&p_intruders_n, &v_intruders_n, &protected_radius_m)?;
    let planes: Vec<f64> = planes_rad.unwrap_or_else(|| quatvo_geometry::PAPER_PLANES_RAD.to_vec());
    let cfg = AvoidConfig {
        planes_rad: &planes,
        alpha_max_rad,
        refine,
        floor: floor(floor_z_n_m, floor_horizon_s)?,
    };
    let a = quatvo_geometry::avoid(&own, &list, &cfg)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let out = PyDict::new(py);
    out.set_item(
        "velocity_n",
        PyArray1::from_vec(py, a.velocity_n.to_array().to_vec()),
    )?;
    out.set_item("delta_rad", a.delta_rad)?;
    out.set_item("alpha_rad", a.alpha_rad)?;
    let (outcome, source, ttc) = match a.outcome {
        AvoidOutcome::Clear => ("clear", None, None),
        AvoidOutcome::Free { source } => ("free", Some(format!("{source:?}").to_lowercase()), None),
        AvoidOutcome::LeastBad { time_to_conflict_s } => {
            ("least_bad", None, Some(time_to_conflict_s))
        }
    };
    out.set_item("outcome", outcome)?;
    out.set_item("source", source)?;
    out.set_item("time_to_conflict_s", ttc.filter(|t| t.is_finite()))?;
    Ok(out)
}
