//! The pairs an airspace scores: the near pairs (within DAA well clear's
//! DTHR, with a margin that the flights' movement since spends), the
//! conflicts found at each guidance step, and the open losses of
//! separation, closed into [`LosRow`]s in id order.
//!
//! The near list holds every pair whose distance was at most
//! `near_m + 2·budget_m` when it was found; while no flight has moved more
//! than `budget_m` since, every pair now within `near_m` is in it.

use crate::broad_phase::Grid;
use crate::error::SimError;
use crate::flight::{AirspaceObserver, Flight, LosRow};
use crate::{FieldVolumes, airspace::AirspaceCounts};
use glam::DVec3;
use std::collections::{BTreeMap, BTreeSet};

/// A loss of separation still open.
#[derive(Clone, Copy, Debug)]
struct Open {
    start_s: f64,
    min_separation_m: f64,
    min_horizontal_m: f64,
    /// The pair's midpoint at the first step of its least distance, m.
    at_n: glam::DVec3,
    /// Still inside at the latest scored step.
    seen: bool,
}

pub(crate) struct Pairs {
    /// Distances below this are a flight's minimum separation, m.
    pub(crate) near_m: f64,
    /// How far a flight may move before the near list is found again, m.
    pub(crate) budget_m: f64,
    /// Near pairs, as indices into the flights (i < j), sorted.
    near: Vec<(u32, u32)>,
    /// Each flight's near flights, ascending: `near_of[starts[i]..starts[i + 1]]`.
    near_of: Vec<u32>,
    starts: Vec<u32>,
    /// Pairs (ids) in conflict at the latest guidance step.
    conflicts: BTreeSet<(u64, u64)>,
    open: BTreeMap<(u64, u64), Open>,
}

/// Calls `f` with every index that may lie within the grid's cell size of
/// `p` (all of them without a grid).
pub(crate) fn candidates(grid: Option<&Grid>, n: usize, p: DVec3, f: impl FnMut(usize)) {
    match grid {
        Some(g) => g.for_each_near(p, f),
        None => (0..n).for_each(f),
    }
}

impl Pairs {
    pub(crate) fn new(near_m: f64, budget_m: f64) -> Self {
        Self {
            near_m,
            budget_m,
            near: Vec::new(),
            near_of: Vec::new(),
            starts: Vec::new(),
            conflicts: BTreeSet::new(),
            open: BTreeMap::new(),
        }
    }

    /// Finds the near pairs again, from the snapshot (`grid` built over it
    /// with cells of at least `near_m + 2·budget_m`), and starts every
    /// flight's movement budget afresh.
    pub(crate) fn rebuild(
        &mut self,
        grid: Option<&Grid>,
        snap_p: &[DVec3],
        flights: &mut [Flight],
    ) {
        let reach = self.near_m + 2.0 * self.budget_m;
        self.near.clear();
        for (i, p) in snap_p.iter().enumerate() {
            candidates(grid, snap_p.len(), *p, |j| {
                if j > i && (snap_p[j] - *p).length() <= reach {
                    self.near.push((i as u32, j as u32));
                }
            });
        }
        self.near.sort_unstable();
        self.index(snap_p.len());
        flights.iter_mut().for_each(|f| f.moved_m = 0.0);
    }

    /// Each of the `n` flights' near flights, from the sorted pairs: flight
    /// i's list holds the a < i of pairs (a, i), then the b > i of (i, b),
    /// each in order, so it ascends.
    fn index(&mut self, n: usize) {
        self.starts.clear();
        self.starts.resize(n + 1, 0);
        for &(i, j) in &self.near {
            self.starts[i as usize + 1] += 1;
            self.starts[j as usize + 1] += 1;
        }
        for k in 0..n {
            self.starts[k + 1] += self.starts[k];
        }
        let mut fill: Vec<u32> = self.starts[..n].to_vec();
        self.near_of.clear();
        self.near_of.resize(self.near.len() * 2, 0);
        for &(i, j) in &self.near {
            self.near_of[fill[i as usize] as usize] = j;
            fill[i as usize] += 1;
            self.near_of[fill[j as usize] as usize] = i;
            fill[j as usize] += 1;
        }
    }

    /// Flight `i`'s near flights (indices, ascending).
    pub(crate) fn neighbours(&self, i: usize) -> &[u32] {
        match (self.starts.get(i), self.starts.get(i + 1)) {
            (Some(&a), Some(&b)) => &self.near_of[a as usize..b as usize],
            _ => &[],
        }
    }

    /// The pairs now in conflict (MVP's state-based detection of the
    /// separation cylinder within `look_ahead_s`); counts the pairs that
    /// were not at the previous guidance step.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn conflicts(
        &mut self,
        grid: Option<&Grid>,
        snap: (&[DVec3], &[DVec3]),
        flights: &[Flight],
        volumes: &FieldVolumes,
        look_ahead_s: f64,
        counts: &mut AirspaceCounts,
    ) {
        let (snap_p, snap_v) = snap;
        let mut now = BTreeSet::new();
        for (i, p) in snap_p.iter().enumerate() {
            candidates(grid, snap_p.len(), *p, |j| {
                if j <= i {
                    return;
                }
                let hit = quatvo_guidance::mvp::detect(
                    snap_p[j] - *p,
                    snap_v[j] - snap_v[i],
                    volumes.nmac_horizontal_m,
                    volumes.nmac_vertical_m,
                    look_ahead_s,
                );
                if hit.is_some() {
                    now.insert((flights[i].id, flights[j].id));
                }
            });
        }
        counts.conflicts += now.difference(&self.conflicts).count() as u64;
        self.conflicts = now;
    }

    /// The losses of separation that start, go on or end at `t`, from each
    /// flight's hits of this step (found with its minimum separation in
    /// the parallel pass: [`Flight::los_hits`]), in flight order.
    pub(crate) fn record_losses(
        &mut self,
        t: f64,
        flights: &mut [Flight],
        radius_m: f64,
        counts: &mut AirspaceCounts,
        observer: &mut dyn AirspaceObserver,
    ) -> Result<(), SimError> {
        for i in 0..flights.len() {
            for k in 0..flights[i].los_hits.len() {
                let (j, d, h, mid) = flights[i].los_hits[k];
                let key = (flights[i].id, flights[j].id);
                let o = self.open.entry(key).or_insert_with(|| {
                    counts.los_events += 1;
                    flights[i].los_count += 1;
                    flights[j].los_count += 1;
                    Open {
                        start_s: t,
                        min_separation_m: d,
                        min_horizontal_m: h,
                        at_n: mid,
                        seen: false,
                    }
                });
                if d < o.min_separation_m {
                    o.min_separation_m = d;
                    o.at_n = mid;
                }
                o.min_horizontal_m = o.min_horizontal_m.min(h);
                o.seen = true;
            }
        }
        let ended: Vec<(u64, u64)> = self
            .open
            .iter_mut()
            .filter_map(|(k, o)| (!std::mem::replace(&mut o.seen, false)).then_some(*k))
            .collect();
        for k in ended {
            self.close(k, t, radius_m, counts, observer)?;
        }
        Ok(())
    }

    fn close(
        &mut self,
        key: (u64, u64),
        t: f64,
        radius_m: f64,
        counts: &mut AirspaceCounts,
        observer: &mut dyn AirspaceObserver,
    ) -> Result<(), SimError> {
        let Some(o) = self.open.remove(&key) else {
            return Ok(());
        };
        counts.los_time_s += t - o.start_s;
        observer.on_los(&LosRow {
            flight_a: key.0,
            flight_b: key.1,
            start_s: o.start_s,
            end_s: t,
            min_separation_m: o.min_separation_m,
            min_horizontal_m: o.min_horizontal_m,
            intrusion_m: radius_m - o.min_horizontal_m,
            at_n: o.at_n,
        })
    }

    /// Closes, at `t`, the open losses of flight `id` (it is ending).
    pub(crate) fn close_flight(
        &mut self,
        id: u64,
        t: f64,
        radius_m: f64,
        counts: &mut AirspaceCounts,
        observer: &mut dyn AirspaceObserver,
    ) -> Result<(), SimError> {
        let keys: Vec<(u64, u64)> = self
            .open
            .keys()
            .filter(|k| k.0 == id || k.1 == id)
            .copied()
            .collect();
        for k in keys {
            self.close(k, t, radius_m, counts, observer)?;
        }
        Ok(())
    }

    /// Closes every open loss at `t` (the run ends).
    pub(crate) fn close_all(
        &mut self,
        t: f64,
        radius_m: f64,
        counts: &mut AirspaceCounts,
        observer: &mut dyn AirspaceObserver,
    ) -> Result<(), SimError> {
        let keys: Vec<(u64, u64)> = self.open.keys().copied().collect();
        for k in keys {
            self.close(k, t, radius_m, counts, observer)?;
        }
        Ok(())
    }

    /// Renumbers the near pairs after flights ended (`new_index[i]`:
    /// flight i's new index, `u32::MAX` if it ended).
    pub(crate) fn forget(&mut self, new_index: &[u32]) {
        self.near.retain_mut(|(i, j)| {
            let (a, b) = (new_index[*i as usize], new_index[*j as usize]);
            (*i, *j) = (a, b);
            a != u32::MAX && b != u32::MAX
        });
        let n = new_index.iter().filter(|&&k| k != u32::MAX).count();
        self.index(n);
    }
}
