//! Columns for numpy: each column is collected into one `Vec` and handed to
//! numpy as that array's memory (`PyArray1::from_vec`: no copy). A column
//! with values that do not apply becomes a `numpy.ma.MaskedArray` (the data
//! under the mask is 0.0), so no array holds NaN.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quatvo_sim::record::{Cell, Record};

/// A float column: a plain array when every value applies, else masked.
pub fn numbers<'py>(py: Python<'py>, values: Vec<Option<f64>>) -> PyResult<Bound<'py, PyAny>> {
    if values.iter().all(Option::is_some) {
        let data: Vec<f64> = values.into_iter().flatten().collect();
        return Ok(PyArray1::from_vec(py, data).into_any());
    }
    let mask: Vec<bool> = values.iter().map(Option::is_none).collect();
    let data: Vec<f64> = values.into_iter().map(|v| v.unwrap_or(0.0)).collect();
    py.import("numpy.ma")?
        .getattr("masked_array")?
        .call1((PyArray1::from_vec(py, data), PyArray1::from_vec(py, mask)))
}

/// One column of a table in the making.
enum Column {
    Numbers(Vec<Option<f64>>),
    Flags(Vec<bool>),
}

/// The records as columns named by `header` (the CSV's names, with units):
/// numbers as float64 arrays, flags as bool arrays.
pub fn trajectory<'py>(
    py: Python<'py>,
    header: &str,
    records: &[Record],
) -> PyResult<Bound<'py, PyDict>> {
    let names: Vec<&str> = header.split(',').collect();
    let mut cols: Vec<Option<Column>> = (0..names.len()).map(|_| None).collect();
    let mut cells = Vec::with_capacity(names.len());
    for r in records {
        cells.clear();
        r.cells(&mut cells);
        for (col, cell) in cols.iter_mut().zip(&cells) {
            let col = col.get_or_insert_with(|| match cell {
                Cell::Number(_) => Column::Numbers(Vec::with_capacity(records.len())),
                Cell::Flag(_) => Column::Flags(Vec::with_capacity(records.len())),
            });
            match (col, cell) {
                (Column::Numbers(v), Cell::Number(x)) => v.push(*x),
                (Column::Flags(v), Cell::Flag(b)) => v.push(*b),
                _ => {
                    return Err(pyo3::exceptions::PyRuntimeError::new_err(
                        "a record's fields changed kind between rows",
                    ));
                }
            }
        }
    }
    let out = PyDict::new(py);
    for (name, col) in names.into_iter().zip(cols) {
        match col {
            Some(Column::Numbers(v)) => out.set_item(name, numbers(py, v)?)?,
            Some(Column::Flags(v)) => out.set_item(name, PyArray1::from_vec(py, v))?,
            None => out.set_item(name, PyArray1::<f64>::zeros(py, 0, false))?,
        }
    }
    Ok(out)
}

/// Rows of serialisable structs as columns, one per field: numbers (and
/// missing values) as float arrays, whole numbers as int64 (masked where
/// missing), strings as lists.
pub fn from_rows<'py, T: serde::Serialize>(
    py: Python<'py>,
    names: &[&str],
    rows: &[T],
) -> PyResult<Bound<'py, PyDict>> {
    let values: Vec<serde_json::Value> = rows
        .iter()
        .map(serde_json::to_value)
        .collect::<Result<_, _>>()
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    let out = PyDict::new(py);
    for name in names {
        let col: Vec<&serde_json::Value> = values
            .iter()
            .map(|v| v.get(*name).unwrap_or(&serde_json::Value::Null))
            .collect();
        out.set_item(*name, json_column(py, &col)?)?;
    }
    Ok(out)
}

fn json_column<'py>(py: Python<'py>, col: &[&serde_json::Value]) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    if col.iter().any(|v| v.is_string()) {
        let strings: Vec<Option<&str>> = col.iter().map(|v| v.as_str()).collect();
        return Ok(strings.into_pyobject(py)?.into_any());
    }
    let whole = col.iter().all(|v| v.is_u64() || v.is_null());
    if whole && col.iter().any(|v| v.is_u64()) {
        let mask: Vec<bool> = col.iter().map(|v| v.is_null()).collect();
        let data: Vec<i64> = col
            .iter()
            .map(|v| {
                v.as_u64()
                    .map_or(0, |u| i64::try_from(u).unwrap_or(i64::MAX))
            })
            .collect();
        let data = PyArray1::from_vec(py, data);
        if !mask.iter().any(|m| *m) {
            return Ok(data.into_any());
        }
        return py
            .import("numpy.ma")?
            .getattr("masked_array")?
            .call1((data, PyArray1::from_vec(py, mask)));
    }
    numbers(py, col.iter().map(|v| Value::as_f64(v)).collect())
}
