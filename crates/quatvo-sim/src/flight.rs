//! One flight of an airspace ([`crate::Airspace`]): its closed loop, what
//! it has flown, and the rows an airspace run reports ([`FlightRow`],
//! [`LosRow`]) to its [`AirspaceObserver`]s.

use crate::error::SimError;
use crate::stepper::UavLoop;
use crate::traffic::SpawnRequest;
use glam::DVec3;
use quatvo_guidance::ObstacleState;

/// How a flight ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlightEnd {
    /// Within its arrival radius Λ of its destination.
    Arrived,
    /// Outside the sector, short of its destination.
    Edge,
    /// Still aloft when the traffic's duration ran out.
    Duration,
}

impl FlightEnd {
    /// Its name in outputs.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            FlightEnd::Arrived => "arrived",
            FlightEnd::Edge => "edge",
            FlightEnd::Duration => "duration",
        }
    }
}

/// One flight, as `flights.parquet` reports it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightRow {
    /// Its id: the order of spawning, from 0.
    pub id: u64,
    /// Its flow (index into the traffic's flows; `None`: a listed spawn).
    pub flow: Option<usize>,
    /// When it asked to enter, s.
    pub requested_s: f64,
    /// When it entered, s (later than asked while its entry was not clear).
    pub spawn_s: f64,
    /// When it ended, s.
    pub end_s: f64,
    /// How.
    pub end: FlightEnd,
    /// The drawn route.
    pub request: SpawnRequest,
    /// Ground path flown, m (the sum of each plant step's displacement).
    pub path_m: f64,
    /// Its direct route, origin to destination, m.
    pub direct_m: f64,
    /// For an arrived flight, the path beyond the direct route to its
    /// arrival circle (`direct_m` − Λ), m.
    pub extra_path_m: Option<f64>,
    /// For an arrived flight, the time beyond that route at its speed, s.
    pub extra_time_s: Option<f64>,
    /// The least distance to another flight, m, if one came within the
    /// run's near range (DAA well clear's DTHR).
    pub min_separation_m: Option<f64>,
    /// Horizontal distance left to its destination when it ended, m.
    pub remaining_m: f64,
    /// The lowest and the highest altitude it flew at (m up, −z of the
    /// n-frame), sampled every plant step.
    pub altitude_range_m: [f64; 2],
    /// Losses of separation it took part in.
    pub los_count: u32,
    /// Guidance steps at which it had more threats than one decision takes
    /// (the nearest were kept).
    pub truncated_decisions: u32,
}

/// One loss of separation (the separation cylinder: the NMAC volume of
/// `[separation]`), as `los.parquet` reports it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LosRow {
    /// The pair's ids, the lower first.
    pub flight_a: u64,
    /// The other.
    pub flight_b: u64,
    /// First plant step inside, s.
    pub start_s: f64,
    /// First plant step outside again (or the end of a flight or the run), s.
    pub end_s: f64,
    /// The least 3-D distance, m.
    pub min_separation_m: f64,
    /// The least horizontal distance, m.
    pub min_horizontal_m: f64,
    /// How deep it went: the cylinder's radius minus the least horizontal
    /// distance, m.
    pub intrusion_m: f64,
    /// Where: the pair's midpoint (n-frame, m) at the first step of its
    /// least 3-D distance.
    pub at_n: DVec3,
}

/// Watches an airspace run: each flight as it ends, each loss of
/// separation as it ends, in a fixed order.
pub trait AirspaceObserver {
    /// A flight has ended.
    ///
    /// # Errors
    /// Any: it stops the run.
    fn on_flight(&mut self, row: &FlightRow) -> Result<(), SimError>;
    /// A loss of separation has ended.
    ///
    /// # Errors
    /// Any: it stops the run.
    fn on_los(&mut self, row: &LosRow) -> Result<(), SimError>;
    /// The snapshot a step scores: at `t_s`, each flight aloft's id and
    /// position (n-frame, m), in id order. For checks; does nothing by
    /// default.
    fn on_snapshot(&mut self, _t_s: f64, _ids: &[u64], _p_n: &[DVec3]) {}
}

/// A flight aloft.
pub(crate) struct Flight {
    pub(crate) id: u64,
    pub(crate) request: SpawnRequest,
    pub(crate) spawn_s: f64,
    pub(crate) uav: UavLoop,
    pub(crate) arrival_radius_m: f64,
    /// Its threats, rebuilt at each guidance step.
    pub(crate) threats: Vec<ObstacleState>,
    pub(crate) path_m: f64,
    /// Distance moved since the near pairs were last found, m.
    pub(crate) moved_m: f64,
    pub(crate) min_separation_m: f64,
    /// The least and the greatest z reached, m (n-frame, down).
    pub(crate) z_range_m: [f64; 2],
    pub(crate) los_count: u32,
    pub(crate) truncated: u32,
    /// (distance, index) of its threats, a buffer.
    pub(crate) candidates: Vec<(f64, usize)>,
    /// Its step failed (the run stops at the first, by id).
    pub(crate) failed: Option<SimError>,
    /// This step's losses of separation with a later flight: its index,
    /// the distance, the horizontal distance (m), and the pair's midpoint
    /// (n-frame, m).
    pub(crate) los_hits: Vec<(usize, f64, f64, DVec3)>,
}

impl Flight {
    /// Its row, ending at `t_s` by `end`.
    pub(crate) fn row(&self, t_s: f64, end: FlightEnd, near_m: f64) -> FlightRow {
        let r = &self.request;
        let direct_m = (r.destination_n - r.origin_n).length();
        let flight_time_s = t_s - self.spawn_s;
        let to_arrival_m = (direct_m - self.arrival_radius_m).max(0.0);
        let arrived = end == FlightEnd::Arrived;
        FlightRow {
            id: self.id,
            flow: r.flow,
            requested_s: r.t_s,
            spawn_s: self.spawn_s,
            end_s: t_s,
            end,
            request: *r,
            path_m: self.path_m,
            direct_m,
            extra_path_m: arrived.then_some(self.path_m - to_arrival_m),
            extra_time_s: arrived.then_some(flight_time_s - to_arrival_m / r.speed_m_s),
            min_separation_m: (self.min_separation_m < near_m).then_some(self.min_separation_m),
            remaining_m: (r.destination_n - self.p_n()).truncate().length(),
            altitude_range_m: [-self.z_range_m[1], -self.z_range_m[0]],
            los_count: self.los_count,
            truncated_decisions: self.truncated,
        }
    }

    /// Its position, n-frame, m.
    pub(crate) fn p_n(&self) -> DVec3 {
        self.uav.plant.state.p_n
    }
}
