//! `quatvo.mvp`'s native half: numpy arrays into
//! `quatvo_guidance::mvp::resolve`, the resolution out as a dict.

use crate::avoid::{rows3, vec3};
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quatvo_guidance::MvpSettings;
use quatvo_guidance::mvp::{heading_only, resolve};
use quatvo_math::require::{bounded, positive};

/// `v` if every component is finite and within the geometry's bound.
fn finite(name: &str, v: glam::DVec3) -> PyResult<glam::DVec3> {
    bounded(&v.to_array(), quatvo_geometry::MAX_COORDINATE)
        .map(|()| v)
        .map_err(|e| PyValueError::new_err(format!("`{name}` {e}")))
}

/// The cylinders' sizes, one per intruder, each positive.
fn sizes(name: &str, a: &PyReadonlyArray1<'_, f64>, n: usize) -> PyResult<Vec<f64>> {
    let a = a.as_array();
    if a.len() != n {
        return Err(PyValueError::new_err(format!(
            "`{name}` has {} values for {n} intruders",
            a.len()
        )));
    }
    a.iter()
        .map(|&x| positive(x).map_err(|v| PyValueError::new_err(format!("`{name}` {v}"))))
        .collect()
}

/// One MVP resolution (`quatvo_guidance::mvp`): positions in m and
/// velocities in m/s in the n-frame (NED); each intruder's zone a cylinder
/// of `radius_m` and `half_height_m`. Returns `velocity_n` (the ownship's
/// velocity plus the summed displacements, its vertical rate kept),
/// `heading_only_n` (that track at the ownship's horizontal speed) and
/// `conflicts` (how many intruders the detection found in conflict). Bad
/// arguments raise `ValueError` naming the argument.
#[pyfunction]
#[pyo3(signature = (p_own_n, v_own_n, p_intruders_n, v_intruders_n, radius_m, half_height_m, look_ahead_s, margin))]
#[allow(clippy::too_many_arguments)]
pub fn mvp<'py>(
    py: Python<'py>,
    p_own_n: PyReadonlyArray1<'py, f64>,
    v_own_n: PyReadonlyArray1<'py, f64>,
    p_intruders_n: PyReadonlyArray2<'py, f64>,
    v_intruders_n: PyReadonlyArray2<'py, f64>,
    radius_m: PyReadonlyArray1<'py, f64>,
    half_height_m: PyReadonlyArray1<'py, f64>,
    look_ahead_s: f64,
    margin: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let settings =
        MvpSettings::new(look_ahead_s, margin).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let p = finite("p_own_n", vec3("p_own_n", &p_own_n)?)?;
    let v = finite("v_own_n", vec3("v_own_n", &v_own_n)?)?;
    let ps = rows3("p_intruders_n", &p_intruders_n)?;
    let vs = rows3("v_intruders_n", &v_intruders_n)?;
    for (name, list) in [("p_intruders_n", &ps), ("v_intruders_n", &vs)] {
        for x in list.iter() {
            finite(name, *x)?;
        }
    }
    if vs.len() != ps.len() {
        return Err(PyValueError::new_err(format!(
            "`p_intruders_n` has {} rows and `v_intruders_n` {}: they must agree",
            ps.len(),
            vs.len()
        )));
    }
    let r = sizes("radius_m", &radius_m, ps.len())?;
    let h = sizes("half_height_m", &half_height_m, ps.len())?;
    let zones = (0..ps.len()).map(|i| (ps[i], vs[i], r[i], h[i]));
    let (velocity, conflicts) = resolve(p, v, zones, &settings);
    let out = PyDict::new(py);
    out.set_item(
        "velocity_n",
        PyArray1::from_vec(py, velocity.to_array().to_vec()),
    )?;
    let hdg = heading_only(velocity, v).to_array().to_vec();
    out.set_item("heading_only_n", PyArray1::from_vec(py, hdg))?;
    out.set_item("conflicts", conflicts)?;
    Ok(out)
}
