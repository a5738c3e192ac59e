//! `quatvo.read_daa`'s native half: a DAIDALUS `.daa` file (either form,
//! with its units row) as numpy columns in the n-frame (NED, m, m/s).

use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::Path;

/// Reads the `.daa` file at `path` (at most the size of a user text file):
/// `name` (a list), `t_s`, `x_n_m`, `y_n_m`, `z_n_m`, `vx_n_m_s`,
/// `vy_n_m_s`, `vz_n_m_s` (one row per state, in file order), and
/// `origin` (`lat_deg`, `lon_deg`, `height_m` of the n-frame's origin for
/// a geodetic file, else None). A bad file raises `ValueError` naming the
/// file and the line.
#[pyfunction]
pub fn read_daa<'py>(py: Python<'py>, path: &str) -> PyResult<Bound<'py, PyDict>> {
    let bad = |e: String| PyValueError::new_err(format!("{path}: {e}"));
    let text = quatvo_io::input::read_text(Path::new(path))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let f = quatvo_io::daa::read_daa(&text).map_err(|e| bad(e.to_string()))?;
    let out = PyDict::new(py);
    let names: Vec<&str> = f.states.iter().map(|s| s.name.as_str()).collect();
    out.set_item("name", names)?;
    let col = |g: &dyn Fn(&quatvo_io::daa::DaaState) -> f64| {
        PyArray1::from_vec(py, f.states.iter().map(g).collect::<Vec<f64>>())
    };
    out.set_item("t_s", col(&|s| s.t_s))?;
    out.set_item("x_n_m", col(&|s| s.p_n.x))?;
    out.set_item("y_n_m", col(&|s| s.p_n.y))?;
    out.set_item("z_n_m", col(&|s| s.p_n.z))?;
    out.set_item("vx_n_m_s", col(&|s| s.v_n.x))?;
    out.set_item("vy_n_m_s", col(&|s| s.v_n.y))?;
    out.set_item("vz_n_m_s", col(&|s| s.v_n.z))?;
    match f.origin {
        Some(o) => {
            let d = PyDict::new(py);
            d.set_item("lat_deg", o.lat_rad.to_degrees())?;
            d.set_item("lon_deg", o.lon_rad.to_degrees())?;
            d.set_item("height_m", o.height_m)?;
            out.set_item("origin", d)?;
        }
        None => out.set_item("origin", py.None())?,
    }
    Ok(out)
}
