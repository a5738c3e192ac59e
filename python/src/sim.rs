//! `quatvo.Simulation`'s native half: a run stepped from Python, as
//! BlueSky's users step theirs. The same stepper and metrics as
//! `quatvo.run`, so a run stepped in any chunks ends with the same summary.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quatvo_sim::{Metrics, SimConfig, Simulation};

/// A scenario's simulation, stepped on demand.
#[pyclass(name = "Simulation", module = "quatvo._core", unsendable)]
pub struct PySimulation {
    config: SimConfig,
    sim: Simulation,
    metrics: Metrics,
    finished: bool,
    failure: crate::policy::Failure,
}

impl PySimulation {
    /// The index of the UAV named `uav`.
    fn index(&self, uav: &str) -> PyResult<usize> {
        let names: Vec<&str> = self
            .config
            .uavs()
            .iter()
            .map(|u| u.spec().name.as_str())
            .collect();
        names
            .iter()
            .position(|n| *n == uav)
            .ok_or_else(|| PyValueError::new_err(format!("`uav` {uav:?} is not one of {names:?}")))
    }

    /// Steps until the time reaches `t_s` or the run ends (nothing if it
    /// already has); whether it has ended.
    fn advance(&mut self, py: Python<'_>, t_s: f64) -> PyResult<bool> {
        if self.finished || self.sim.time_s() >= t_s {
            return Ok(self.finished);
        }
        let (sim, metrics) = (&mut self.sim, &mut self.metrics);
        let stop = crate::interrupt::in_chunks(py, |deadline| {
            crate::interrupt::steps_until(sim, t_s, &mut [metrics], deadline)
        });
        self.failure.raise()?;
        let stop = stop?.map_err(|e| crate::run::to_py(py, &e))?;
        self.finished = !matches!(stop, quatvo_sim::Stop::Limit);
        Ok(self.finished)
    }
}

#[pymethods]
impl PySimulation {
    /// Loads `scenario` (`kind`: "path", "toml" or "dict") at t = 0.
    #[new]
    #[pyo3(signature = (kind, scenario, policies=None))]
    fn new(
        py: Python<'_>,
        kind: &str,
        scenario: &Bound<'_, PyAny>,
        policies: Option<Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let config =
            crate::run::load_source(kind, scenario).map_err(|e| crate::run::to_py(py, &e))?;
        let sim = Simulation::new(&config).map_err(|e| crate::run::to_py(py, &e))?;
        let failure = crate::policy::Failure::default();
        let sim = crate::policy::attach(&config, sim, policies.as_ref(), &failure)?;
        let metrics = Metrics::new(&config);
        Ok(Self {
            config,
            sim,
            metrics,
            finished: false,
            failure,
        })
    }

    /// Encounter `encounter` of the campaign file `path`, for the arm
    /// `arm` (`quatvo`, `none`, `paper`, `mvp` or `fixed:<deg>`; the
    /// baselines with a velocity source of their own fly from campaigns
    /// only), placed as the campaign places it; returns the simulation and
    /// the encounter's draw (`quatvo.campaign.draws`'s names).
    #[staticmethod]
    #[pyo3(signature = (path, encounter, arm, policies=None))]
    fn from_campaign<'py>(
        py: Python<'py>,
        path: &str,
        encounter: u64,
        arm: &str,
        policies: Option<Bound<'py, PyDict>>,
    ) -> PyResult<(Self, Bound<'py, PyDict>)> {
        use quatvo_campaign::Arm;
        let cerr = |e: String| crate::CampaignError::new_err(e);
        let parsed = Arm::parse(arm).map_err(|p| cerr(format!("`arm`: {p}")))?;
        if matches!(
            parsed,
            Arm::Orca | Arm::OrcaPlain | Arm::TcasLike | Arm::External
        ) {
            return Err(cerr(format!(
                "`arm`: `{arm}` brings its own velocity source; step `quatvo` with a policy instead"
            )));
        }
        let (c, _, _) = quatvo_campaign::shard::load(std::path::Path::new(path), None)
            .map_err(|e| cerr(e.to_string()))?;
        if encounter >= quatvo_campaign::file::MAX_ENCOUNTERS {
            return Err(cerr(format!(
                "`encounter` must be below {}, got {encounter}",
                quatvo_campaign::file::MAX_ENCOUNTERS
            )));
        }
        let (draw, config) = py
            .detach(|| quatvo_campaign::encounter_config(&c, encounter, parsed))
            .map_err(|e| cerr(e.to_string()))?;
        let sim = Simulation::new(&config).map_err(|e| crate::run::to_py(py, &e))?;
        let failure = crate::policy::Failure::default();
        let sim = crate::policy::attach(&config, sim, policies.as_ref(), &failure)?;
        let d = PyDict::new(py);
        d.set_item("id", draw.index)?;
        d.set_item("time_to_cpa_s", draw.time_to_cpa_s)?;
        d.set_item("horizontal_miss_m", draw.horizontal_miss_m)?;
        d.set_item("side", draw.side)?;
        d.set_item("vertical_miss_m", draw.vertical_miss_m)?;
        d.set_item("approach_angle_deg", draw.approach_angle_rad.to_degrees())?;
        d.set_item("intruder_speed_m_s", draw.intruder_speed_m_s)?;
        d.set_item("intruder_climb_m_s", draw.intruder_climb_m_s)?;
        let m = draw.manoeuvre;
        d.set_item("intruder_turn_rate_deg_s", m.turn_rate_rad_s.to_degrees())?;
        d.set_item("intruder_climb_change_m_s", m.climb_change_m_s)?;
        d.set_item("manoeuvre_before_cpa_s", m.before_cpa_s)?;
        d.set_item("intruders", draw.intruders)?;
        d.set_item("redraws", draw.redraws)?;
        let metrics = Metrics::new(&config);
        let me = Self {
            config,
            sim,
            metrics,
            finished: false,
            failure,
        };
        Ok((me, d))
    }

    /// Each UAV's guidance settings as the scenario gives them, by name:
    /// `goal_n_m` (NED, m), `guidance_period_s`, `protected_radius_m`,
    /// `safe_distance_m`.
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for u in self.config.uavs() {
            let g = u.guidance();
            let d = PyDict::new(py);
            d.set_item(
                "goal_n_m",
                PyArray1::from_vec(py, g.goal_n.to_array().to_vec()),
            )?;
            d.set_item("guidance_period_s", g.period_s)?;
            d.set_item("protected_radius_m", g.protected_radius_m)?;
            d.set_item("safe_distance_m", g.safe_distance_m)?;
            out.set_item(u.spec().name.as_str(), d)?;
        }
        Ok(out)
    }

    /// Every obstacle's true state now, in file order: `p_n_m` and
    /// `v_n_m_s` (NED), arrays of shape (M, 3), and `protected_radius_m`
    /// (M,; NaN-free: the scenario's radius where the obstacle has none).
    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = self.sim.time_s();
        let obs = self.config.obstacles();
        let states: Vec<_> = obs.iter().map(|o| o.at(t)).collect();
        let r_ps = self.config.ownship().guidance().protected_radius_m;
        let flat = |f: &dyn Fn(&quatvo_guidance::ObstacleState) -> glam::DVec3| -> PyResult<_> {
            let v: Vec<f64> = states.iter().flat_map(|s| f(s).to_array()).collect();
            PyArray1::from_vec(py, v)
                .reshape([states.len(), 3])
                .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
        };
        let d = PyDict::new(py);
        d.set_item("p_n_m", flat(&|s| s.p_n)?)?;
        d.set_item("v_n_m_s", flat(&|s| s.v_n)?)?;
        let r: Vec<f64> = states
            .iter()
            .map(|s| s.protected_radius_m.unwrap_or(r_ps))
            .collect();
        d.set_item("protected_radius_m", PyArray1::from_vec(py, r))?;
        Ok(d)
    }

    /// Steps for `seconds` of simulated time (whole plant steps: until the
    /// time is at least that much later), or to the run's end; whether the
    /// run has ended.
    fn step(&mut self, py: Python<'_>, seconds: f64) -> PyResult<bool> {
        if !(seconds > 0.0 && seconds.is_finite() && seconds <= 1e7) {
            return Err(PyValueError::new_err(format!(
                "`seconds` must be positive, finite and at most 1e7, got {seconds}"
            )));
        }
        let t = self.sim.time_s() + seconds;
        self.advance(py, t)
    }

    /// Steps until the time is at least `t_s`, or to the run's end;
    /// whether the run has ended.
    fn run_until(&mut self, py: Python<'_>, t_s: f64) -> PyResult<bool> {
        if !t_s.is_finite() {
            return Err(PyValueError::new_err(format!(
                "`t_s` must be finite, got {t_s}"
            )));
        }
        self.advance(py, t_s)
    }

    /// The simulated time, s.
    #[getter]
    fn time_s(&self) -> f64 {
        self.sim.time_s()
    }

    /// Whether the run has ended (every UAV arrived, or the duration ran
    /// out).
    #[getter]
    fn finished(&self) -> bool {
        self.finished
    }

    /// Every UAV's true state now: by name, `p_n_m` and `v_n_m_s` (NED)
    /// and `q_nb` (scalar first), as numpy arrays; a UAV that has arrived
    /// and left is absent.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for (i, u) in self.config.uavs().iter().enumerate() {
            let Some(s) = self.sim.state(i) else { continue };
            let d = PyDict::new(py);
            d.set_item("p_n_m", PyArray1::from_vec(py, s.p_n.to_array().to_vec()))?;
            d.set_item(
                "v_n_m_s",
                PyArray1::from_vec(py, s.v_n().to_array().to_vec()),
            )?;
            let q = s.q_nb;
            d.set_item("q_nb", PyArray1::from_vec(py, vec![q.w, q.x, q.y, q.z]))?;
            out.set_item(u.spec().name.as_str(), d)?;
        }
        Ok(out)
    }

    /// Sends the UAV named `uav` to `goal_n_m` (NED, m) from the next
    /// guidance step.
    fn set_goal(&mut self, py: Python<'_>, uav: &str, goal_n_m: [f64; 3]) -> PyResult<()> {
        let i = self.index(uav)?;
        self.sim
            .set_goal(i, glam::DVec3::from_array(goal_n_m))
            .map_err(|e| {
                PyValueError::new_err(format!("`goal_n_m`: {}", crate::run::to_py(py, &e)))
            })
    }

    /// Switches the UAV named `uav`'s avoidance on or off from the next
    /// guidance step.
    fn set_avoidance(&mut self, uav: &str, enabled: bool) -> PyResult<()> {
        let i = self.index(uav)?;
        self.sim
            .set_avoidance(i, enabled)
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// summary.json's text for the run so far.
    fn summary_json(&self) -> PyResult<String> {
        serde_json::to_string_pretty(&self.metrics.summary())
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
    }
}
