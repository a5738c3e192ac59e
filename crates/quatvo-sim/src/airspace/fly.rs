//! The airspace's parallel step: the pairs at a guidance step, then every
//! flight's guidance (against its threats from the snapshot), control and
//! plant step, on rayon's threads.

use super::{Airspace, BroadPhase, intruder, widest_gate_m};
use crate::broad_phase::Grid;
use crate::error::SimError;
use crate::flight::Flight;
use crate::stepper::fail;
use glam::DVec3;
use quatvo_geometry::MAX_INTRUDERS;
use quatvo_guidance::{GuidanceConfig, protected_radius_m, threat_range_m};
use rayon::prelude::*;

/// What every flight's step reads: the snapshot, the grid, the near pairs.
struct Traffic<'a> {
    pairs: &'a super::Pairs,
    volumes: &'a crate::FieldVolumes,
    snap_p: &'a [DVec3],
    snap_v: &'a [DVec3],
    grid: Option<&'a Grid>,
    guidance: &'a GuidanceConfig,
    protected_m: f64,
}

impl Airspace {
    /// At a guidance step: the grid over the snapshot, the near pairs and
    /// the conflicts.
    pub(super) fn find_pairs(&mut self) {
        let fastest = self.snap_v.iter().map(|v| v.length()).fold(0.0, f64::max);
        let g = &self.template.guidance;
        let look_ahead_s = g.lookahead_time_s.max(10.0);
        // MVP's detection floors the relative speed at 1 mm/s: +1 m/s holds it.
        let conflict_m = self.volumes.nmac_horizontal_m + look_ahead_s * (2.0 * fastest + 1.0);
        let near_m = self.pairs.near_m + 2.0 * self.pairs.budget_m;
        let radius = widest_gate_m(g, fastest).max(conflict_m).max(near_m);
        self.grid
            .build(self.snap_p.iter().map(|p| Some(*p)), radius);
        let grid = (self.broad_phase == BroadPhase::Grid).then_some(&self.grid);
        self.pairs.rebuild(grid, &self.snap_p, &mut self.flights);
        let snap = (&self.snap_p[..], &self.snap_v[..]);
        let (v, c) = (&self.volumes, &mut self.counts);
        self.pairs
            .conflicts(grid, snap, &self.flights, v, look_ahead_s, c);
    }

    /// Between guidance steps, once a flight has spent its movement budget:
    /// the near pairs again.
    pub(super) fn rebuild_near(&mut self) {
        let near_m = self.pairs.near_m + 2.0 * self.pairs.budget_m;
        self.grid
            .build(self.snap_p.iter().map(|p| Some(*p)), near_m);
        let grid = (self.broad_phase == BroadPhase::Grid).then_some(&self.grid);
        self.pairs.rebuild(grid, &self.snap_p, &mut self.flights);
    }

    /// Every flight's guidance (at a guidance step), control (when due) and
    /// plant step, in parallel; the first failure by id stops the run.
    pub(super) fn fly(&mut self, t: f64, guide: bool, control: bool) -> Result<(), SimError> {
        let dt = self.time.spec.plant_step_s;
        let ctrl_dt = dt * self.time.steps_per_control as f64;
        let steady = self.wind.steady_n;
        let g = &self.template.guidance;
        let traffic = Traffic {
            pairs: &self.pairs,
            volumes: &self.volumes,
            snap_p: &self.snap_p,
            snap_v: &self.snap_v,
            grid: (self.broad_phase == BroadPhase::Grid).then_some(&self.grid),
            guidance: g,
            protected_m: protected_radius_m(g.protected_radius_m, g.protect),
        };
        self.flights.par_iter_mut().enumerate().for_each(|(i, f)| {
            separations(f, i, &traffic);
            if guide {
                guide_one(f, i, t, &traffic);
            }
            if let Err(e) = fly_one(f, t, dt, control.then_some((steady, ctrl_dt))) {
                f.failed = Some(e);
            }
        });
        match self.flights.iter_mut().find_map(|f| f.failed.take()) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// Flight `i`'s separations on the snapshot: its minimum separation
/// (within DTHR), and its losses of separation with later flights.
fn separations(f: &mut Flight, i: usize, tr: &Traffic<'_>) {
    f.los_hits.clear();
    let p = tr.snap_p[i];
    let near_m = tr.pairs.near_m;
    for &j in tr.pairs.neighbours(i) {
        let j = j as usize;
        let s = tr.snap_p[j] - p;
        let d = s.length();
        if d < near_m {
            f.min_separation_m = f.min_separation_m.min(d);
        }
        if j > i && tr.volumes.nmac(s) {
            f.los_hits.push((j, d, s.truncate().length(), p + 0.5 * s));
        }
    }
}

/// Flight `i`'s guidance step against the flights within its threat gate,
/// in id order (the nearest [`MAX_INTRUDERS`] if there are more).
fn guide_one(f: &mut Flight, i: usize, t: f64, tr: &Traffic<'_>) {
    let (p, v) = (tr.snap_p[i], tr.snap_v[i]);
    let g = tr.guidance;
    f.candidates.clear();
    super::pairs::candidates(tr.grid, tr.snap_p.len(), p, |j| {
        if j == i {
            return;
        }
        let d = (tr.snap_p[j] - p).length();
        let speed = (v - tr.snap_v[j]).length();
        let gate = threat_range_m(g.safe_distance_m, tr.protected_m, g.lookahead_time_s, speed);
        if d <= gate {
            f.candidates.push((d, j));
        }
    });
    if f.candidates.len() > MAX_INTRUDERS {
        f.candidates
            .sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        f.candidates.truncate(MAX_INTRUDERS);
        f.truncated += 1;
    }
    f.candidates.sort_unstable_by_key(|c| c.1);
    f.threats.clear();
    let threats = f
        .candidates
        .iter()
        .map(|&(_, j)| intruder(tr.snap_p[j], tr.snap_v[j]));
    f.threats.extend(threats);
    let command = f.uav.guidance.step(t, &f.uav.kinematics(), &f.threats);
    f.uav.command = Some(command);
}

/// Flight `f`'s control (with the wind over the period, when due) and
/// plant step.
fn fly_one(f: &mut Flight, t: f64, dt: f64, control: Option<(DVec3, f64)>) -> Result<(), SimError> {
    if let Some((steady, ctrl_dt)) = control {
        f.uav.update_wind(steady, ctrl_dt);
        f.uav
            .control(t, ctrl_dt)
            .map_err(|e| fail(t, &format!("flight {}: {e}", f.id)))?;
    }
    let before = f.uav.plant.state.p_n;
    let report = f
        .uav
        .plant
        .step_in_wind(f.uav.controls, dt, f.uav.wind_n)
        .map_err(|e| fail(t, &format!("flight {}: {e}", f.id)))?;
    f.uav.applied = report.applied;
    let moved = (f.uav.plant.state.p_n - before).length();
    f.path_m += moved;
    f.moved_m += moved;
    let z = f.uav.plant.state.p_n.z;
    f.z_range_m = [f.z_range_m[0].min(z), f.z_range_m[1].max(z)];
    Ok(())
}
