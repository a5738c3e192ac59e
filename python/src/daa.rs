//! `quatvo.read_daa` and `quatvo.write_daa`: a DAIDALUS `.daa` file (either
//! form, with its units row) read as numpy columns in the n-frame (NED, m,
//! m/s), and such columns written back in the Euclidean form.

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

/// One float column of `columns`, by name, or an error naming it.
fn column(columns: &Bound<'_, PyDict>, name: &str, n: Option<usize>) -> PyResult<Vec<f64>> {
    let bad = |p: String| PyValueError::new_err(format!("write_daa: `{name}` {p}"));
    let v: Vec<f64> = columns
        .get_item(name)?
        .ok_or_else(|| bad("is missing".into()))?
        .extract()
        .map_err(|_| bad("must be a sequence of numbers".into()))?;
    if let Some(n) = n.filter(|&n| n != v.len()) {
        return Err(bad(format!("has {} values, `name` has {n}", v.len())));
    }
    if let Some(i) = v.iter().position(|x| !(x.is_finite() && x.abs() <= 1e9)) {
        return Err(PyValueError::new_err(format!(
            "write_daa: `{name}[{i}]` = {} is not a finite number within 10^9",
            v[i]
        )));
    }
    Ok(v)
}

/// Writes `columns` (the shape [`read_daa`] returns: `name`, `t_s`,
/// `x_n_m` … `vz_n_m_s`, n-frame) to `path` as a Euclidean `.daa` file
/// (SI units row), atomically. A geodetic file's `origin` is not written:
/// the file is in the n-frame. A bad column raises `ValueError` naming it.
#[pyfunction]
pub fn write_daa(path: &str, columns: &Bound<'_, PyDict>) -> PyResult<()> {
    let names: Vec<String> = columns
        .get_item("name")?
        .ok_or_else(|| PyValueError::new_err("write_daa: `name` is missing"))?
        .extract()
        .map_err(|_| PyValueError::new_err("write_daa: `name` must be a list of strings"))?;
    if let Some(i) = names.iter().position(|s| s.trim().is_empty()) {
        return Err(PyValueError::new_err(format!(
            "write_daa: `name`[{i}] is empty"
        )));
    }
    let n = Some(names.len());
    let keys = [
        "t_s", "x_n_m", "y_n_m", "z_n_m", "vx_n_m_s", "vy_n_m_s", "vz_n_m_s",
    ];
    let mut cols = Vec::with_capacity(keys.len());
    for k in keys {
        cols.push(column(columns, k, n)?);
    }
    let mut w = quatvo_io::daa::DaaWriter::new();
    for (i, name) in names.iter().enumerate() {
        let v3 = |a: usize| glam::DVec3::new(cols[a][i], cols[a + 1][i], cols[a + 2][i]);
        w.row(name, cols[0][i], v3(1), v3(4));
    }
    quatvo_io::output::write_atomic(Path::new(path), w.finish().as_bytes())
        .map_err(|e| PyValueError::new_err(e.to_string()))
}
