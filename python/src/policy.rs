//! A Python callable as the avoidance decision: a
//! `quatvo_guidance::VelocitySource` that calls it at each guidance step
//! while the avoidance mode is on (the mode logic, the avoidance task and
//! everything below stay quatvo's, as for the ORCA baseline).
//!
//! The callable gets one dict, the arguments of `quatvo.avoid` and what a
//! decision needs beside them (`policy_context` below), and returns the
//! avoidance velocity (three numbers, NED, m/s) or `None` to keep the last.
//! An exception, or a velocity that is not three finite numbers, ends the
//! flight: it is kept, the flight's stop flag is set, and the caller raises
//! it when the flight returns ([`Failure::raise`]).

use glam::DVec3;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quatvo_guidance::{GuidanceConfig, KinematicState, ObstacleState, VelocitySource};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// The first error of a policy's flight, shared by every source made for
/// it (a campaign makes one per encounter and arm).
#[derive(Clone, Default)]
pub struct Failure {
    error: Arc<Mutex<Option<PyErr>>>,
    /// Set on the first error, so that a campaign starts no more
    /// encounters.
    pub stop: Arc<AtomicBool>,
}

impl Failure {
    fn keep(&self, e: PyErr) {
        if let Ok(mut slot) = self.error.lock() {
            slot.get_or_insert(e);
        }
        self.stop.store(true, Ordering::Relaxed);
    }

    fn failed(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// The kept error, if the policy failed.
    pub fn raise(&self) -> PyResult<()> {
        match self.error.lock().ok().and_then(|mut e| e.take()) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// A Python callable deciding the avoidance velocity of one UAV.
pub struct PyPolicy {
    f: Py<PyAny>,
    config: GuidanceConfig,
    failure: Failure,
}

impl PyPolicy {
    /// `f` deciding for a UAV with guidance `config`; errors go to
    /// `failure`.
    pub fn new(f: Py<PyAny>, config: &GuidanceConfig, failure: Failure) -> Self {
        Self {
            f,
            config: config.clone(),
            failure,
        }
    }

    fn decide(
        &self,
        py: Python<'_>,
        state: &KinematicState,
        intruders: &[(ObstacleState, f64)],
    ) -> PyResult<Option<DVec3>> {
        let ctx = policy_context(py, &self.config, state, intruders)?;
        let out = self.f.bind(py).call1((ctx,))?;
        if out.is_none() {
            return Ok(None);
        }
        let v: Vec<f64> = out.extract().map_err(|_| bad_return(&out))?;
        match v.as_slice() {
            [n, e, d] if v.iter().all(|x| x.is_finite()) => Ok(Some(DVec3::new(*n, *e, *d))),
            _ => Err(bad_return(&out)),
        }
    }
}

fn bad_return(out: &Bound<'_, PyAny>) -> PyErr {
    pyo3::exceptions::PyValueError::new_err(format!(
        "the policy must return None or a velocity of 3 finite numbers (north, east, down, m/s), \
         got {}",
        out.repr().map_or_else(|_| "?".into(), |r| r.to_string())
    ))
}

impl VelocitySource for PyPolicy {
    fn name(&self) -> &'static str {
        "python"
    }

    fn velocity(
        &mut self,
        state: &KinematicState,
        intruders: &[(ObstacleState, f64)],
    ) -> Option<DVec3> {
        if self.failure.failed() {
            return None;
        }
        Python::attach(|py| match self.decide(py, state, intruders) {
            Ok(v) => v,
            Err(e) => {
                self.failure.keep(e);
                None
            }
        })
    }
}

fn vec<'py>(py: Python<'py>, v: DVec3) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v.to_array().to_vec())
}

fn rows<'py>(
    py: Python<'py>,
    v: impl Iterator<Item = DVec3>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = v.flat_map(|x| x.to_array()).collect();
    let n = flat.len() / 3;
    PyArray1::from_vec(py, flat)
        .reshape([n, 3])
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
}

/// The dict a policy gets: the ownship (`p_own_n`, `v_own_n`, `q_nb`,
/// scalar first), the intruders within their threat range
/// (`p_intruders_n`, `v_intruders_n`, `protected_radius_m`, as
/// `quatvo.avoid` takes them; and each one's track's `turn_rate_rad_s`,
/// positive to the right, and `climb_accel_m_s2`, positive up, as intent
/// takes them, 0 where the track shows none or intent is straight), the
/// frame the built-in decisions solve in (`v_decision_n` and `s_frame_n`,
/// rows x_s, y_s, z_s in n), and the
/// guidance's `goal_n_m`, `alpha_max_rad`, `response_delay_s`,
/// `response_turn_rate_rad_s` and `period_s`.
pub fn policy_context<'py>(
    py: Python<'py>,
    g: &GuidanceConfig,
    state: &KinematicState,
    intruders: &[(ObstacleState, f64)],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("p_own_n", vec(py, state.p_n))?;
    d.set_item("v_own_n", vec(py, state.v_n))?;
    let q = state.q_nb;
    d.set_item("q_nb", PyArray1::from_vec(py, vec![q.w, q.x, q.y, q.z]))?;
    let (v_dec, frame) = quatvo_guidance::decision_frame(g.plane_frame, state);
    d.set_item("v_decision_n", vec(py, v_dec))?;
    d.set_item(
        "s_frame_n",
        rows(py, [frame.x, frame.y, frame.z].into_iter())?,
    )?;
    d.set_item(
        "p_intruders_n",
        rows(py, intruders.iter().map(|(o, _)| o.p_n))?,
    )?;
    d.set_item(
        "v_intruders_n",
        rows(py, intruders.iter().map(|(o, _)| o.v_n))?,
    )?;
    let per = |f: fn(&ObstacleState) -> f64| {
        PyArray1::from_vec(py, intruders.iter().map(|(o, _)| f(o)).collect())
    };
    d.set_item(
        "protected_radius_m",
        PyArray1::from_vec(py, intruders.iter().map(|(_, r)| *r).collect()),
    )?;
    d.set_item("turn_rate_rad_s", per(|o| o.turn_rate_rad_s))?;
    d.set_item("climb_accel_m_s2", per(|o| o.climb_accel_m_s2))?;
    d.set_item("goal_n_m", vec(py, g.goal_n))?;
    d.set_item("alpha_max_rad", g.alpha_max_rad)?;
    d.set_item("response_delay_s", g.response.delay_s)?;
    d.set_item("response_turn_rate_rad_s", g.response.turn_rate_rad_s)?;
    d.set_item("period_s", g.period_s)?;
    Ok(d)
}

/// `sim` with each UAV named in `policies` (name, or `None` for the
/// first UAV, → callable) deciding by its callable; errors go to `failure`. A name that is no UAV's, a value
/// that is not callable, or a UAV whose decision is `"most-urgent"` (which
/// takes no outside velocity) is a `ValueError` naming it.
pub fn attach(
    config: &quatvo_sim::SimConfig,
    mut sim: quatvo_sim::Simulation,
    policies: Option<&Bound<'_, PyDict>>,
    failure: &Failure,
) -> PyResult<quatvo_sim::Simulation> {
    let Some(policies) = policies else {
        return Ok(sim);
    };
    let names: Vec<&str> = config
        .uavs()
        .iter()
        .map(|u| u.spec().name.as_str())
        .collect();
    for (k, f) in policies.iter() {
        // `None`: the first UAV, the ownship.
        let name: String = match k.extract::<Option<String>>()? {
            Some(n) => n,
            None => names.first().map(|n| (*n).to_owned()).unwrap_or_default(),
        };
        let i = names.iter().position(|n| *n == name).ok_or_else(|| {
            pyo3::exceptions::PyValueError::new_err(format!(
                "`policy`: {name:?} is not one of the scenario's UAVs {names:?}"
            ))
        })?;
        if !f.is_callable() {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "`policy` for {name:?} must be callable, got {}",
                f.get_type().name()?
            )));
        }
        let g = config.uavs()[i].guidance();
        if g.decision == quatvo_guidance::Decision::MostUrgent {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "`policy` for {name:?}: its scenario's `avoidance.decision` is \"most-urgent\", \
                 which takes no outside velocity; use \"all-threats\""
            )));
        }
        let source = PyPolicy::new(f.unbind(), g, failure.clone());
        sim = sim.with_velocity_source(i, Box::new(source));
    }
    Ok(sim)
}
