//! Every flight's track of one airspace cell, sampled for its top view
//! (`top-view.svg`), in memory that stays bounded in the duration: each
//! flight aloft is sampled every [`TRACK_EVERY_S`] on the run's snapshots,
//! and when the tracks hold more than [`MAX_TRACK_POINTS`] the sampling
//! halves (every other sample of every track is dropped, by the sample's
//! index in the run, so every track keeps the same instants). Losses of
//! separation are kept as where their pair was closest.

use quatvo_sim::{AirspaceObserver, FlightRow, LosRow, SimError};
use std::collections::BTreeMap;

/// The first sampling interval of the tracks, s.
pub const TRACK_EVERY_S: f64 = 10.0;
/// The most track points kept (about 8 MB; an SVG of a few MB).
pub const MAX_TRACK_POINTS: usize = 300_000;

/// One track: the index of its first sample in the run, and each sample's
/// (north, east), m.
#[derive(Clone, Debug, Default)]
pub struct Track {
    first: u64,
    /// (north, east), m.
    pub points: Vec<[f32; 2]>,
}

/// The tracks and the losses of one cell.
#[derive(Clone, Debug)]
pub struct Tracks {
    every_s: f64,
    /// Samples are taken at indices that are multiples of `stride`.
    stride: u64,
    next_index: u64,
    aloft: BTreeMap<u64, Track>,
    /// The tracks of the flights that ended, in order of ending.
    pub done: Vec<Track>,
    points: usize,
    /// Where each loss of separation was closest: (north, east), m.
    pub losses: Vec<[f32; 2]>,
}

impl Default for Tracks {
    fn default() -> Self {
        Self {
            every_s: TRACK_EVERY_S,
            stride: 1,
            next_index: 0,
            aloft: BTreeMap::new(),
            done: Vec::new(),
            points: 0,
            losses: Vec::new(),
        }
    }
}

impl Tracks {
    /// The sampling interval now, s.
    #[must_use]
    pub fn every_s(&self) -> f64 {
        self.every_s * self.stride as f64
    }

    /// Every track, those still aloft last.
    pub fn all(&self) -> impl Iterator<Item = &Track> {
        self.done.iter().chain(self.aloft.values())
    }

    /// Keeps every other sample instant.
    fn halve(&mut self) {
        let old = self.stride;
        let stride = old * 2;
        let keep = |t: &mut Track| {
            let first = t.first;
            let mut i = first;
            t.points.retain(|_| {
                let k = i % stride == 0;
                i += old;
                k
            });
            t.first = first.div_ceil(stride) * stride;
        };
        self.aloft.values_mut().for_each(keep);
        self.done.iter_mut().for_each(keep);
        self.stride = stride;
        self.points = self.all().map(|t| t.points.len()).sum();
    }
}

impl AirspaceObserver for Tracks {
    fn on_flight(&mut self, row: &FlightRow) -> Result<(), SimError> {
        if let Some(t) = self.aloft.remove(&row.id) {
            self.done.push(t);
        }
        Ok(())
    }

    fn on_los(&mut self, row: &LosRow) -> Result<(), SimError> {
        self.losses.push([row.at_n.x as f32, row.at_n.y as f32]);
        Ok(())
    }

    fn on_snapshot(&mut self, t_s: f64, ids: &[u64], p_n: &[glam::DVec3]) {
        // Sample index k is at k · TRACK_EVERY_S (a tolerance of a
        // microsecond for the plant step's rounding).
        let k = self.next_index;
        if t_s + 1e-6 < k as f64 * self.every_s {
            return;
        }
        self.next_index += 1;
        if k % self.stride != 0 {
            return;
        }
        for (&id, p) in ids.iter().zip(p_n) {
            self.aloft
                .entry(id)
                .or_insert_with(|| Track {
                    first: k,
                    points: Vec::new(),
                })
                .points
                .push([p.x as f32, p.y as f32]);
        }
        self.points += ids.len();
        while self.points > MAX_TRACK_POINTS {
            self.halve();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Halving keeps the samples at even multiples of the new stride,
    /// counted by hand: a track that starts at sample 3 keeps 4, 6, 8.
    #[test]
    fn halving_keeps_the_same_instants_in_every_track() {
        let mut t = Tracks::default();
        t.aloft.insert(
            1,
            Track {
                first: 3,
                points: (3..10).map(|i| [i as f32, 0.0]).collect(),
            },
        );
        t.aloft.insert(
            2,
            Track {
                first: 0,
                points: (0..10).map(|i| [i as f32, 0.0]).collect(),
            },
        );
        t.halve();
        let kept = |id| t.aloft[&id].points.iter().map(|p| p[0]).collect::<Vec<_>>();
        assert_eq!(kept(1), [4.0, 6.0, 8.0]);
        assert_eq!(kept(2), [0.0, 2.0, 4.0, 6.0, 8.0]);
        assert_eq!(t.aloft[&1].first, 4);
        assert_eq!(t.points, 8);
        assert_eq!(t.every_s(), 20.0);
    }
}
