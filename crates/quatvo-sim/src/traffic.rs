//! Traffic that comes and goes: [`TrafficSpec`] (`[traffic]` of an
//! airspace file: a sector, flows, a seed and a duration), validated once
//! here, and the flights it asks for, drawn up front by seed
//! ([`TrafficSpec::schedule`]).
//!
//! Conventions: the sector is an NED box, `north_m` and `east_m` as
//! `[min, max]`; heights (`altitude_band_m`, `layers_m`) are metres up
//! from the NED origin's level (z = −height). Each flow is a Poisson
//! process of `rate_per_hour`; a flight flies level at one drawn altitude
//! and speed from its origin to its destination. "edge" draws a point on
//! the sector's boundary, each edge weighted by its length; an edge
//! destination lies on another edge than the origin's.

use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The most flights one traffic spec may ask for (the sum over flows of
/// rate × duration, as expected; and as drawn).
pub const MAX_FLIGHTS: f64 = 1e6;
/// The largest sector side, m (1,000 km).
pub const MAX_SECTOR_M: f64 = 1e6;
/// The longest traffic duration, s (a day).
pub const MAX_DURATION_S: f64 = 86_400.0;
/// Attempts to draw a route at least `min_route_m` long before the flow
/// is refused.
const ROUTE_ATTEMPTS: u32 = 1000;

/// `[traffic]`: where, how much, for how long, by which seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TrafficSpec {
    /// The seed of the spawn schedule (default 0).
    #[serde(default)]
    pub seed: u64,
    /// Flight time of the airspace, s.
    pub duration_s: f64,
    /// Shortest route drawn, m (default 1,000): shorter draws are redrawn.
    #[serde(default = "default_min_route_m")]
    pub min_route_m: f64,
    /// When an entry is clear (default `"conflict-free"`).
    #[serde(default)]
    pub spawn_clearance: SpawnClearance,
    /// The sector.
    pub sector: SectorSpec,
    /// The flows (default none; a traffic needs flows or spawns).
    #[serde(default)]
    pub flows: Vec<FlowSpec>,
    /// Flights listed one by one (`[[traffic.spawns]]`), beside or instead
    /// of the flows: a peer's or a recorded traffic's own states.
    #[serde(default)]
    pub spawns: Vec<SpawnSpec>,
}

/// `[[traffic.spawns]]`: one listed flight.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SpawnSpec {
    /// When it asks to enter, s.
    pub t_s: f64,
    /// Its entry point, n-frame, m (within the sector).
    #[serde(deserialize_with = "quatvo_math::exact::array")]
    pub origin_n_m: [f64; 3],
    /// Its destination, n-frame, m (within the sector).
    #[serde(deserialize_with = "quatvo_math::exact::array")]
    pub destination_n_m: [f64; 3],
    /// Its speed, m/s.
    pub speed_m_s: f64,
}

/// When a flight may enter.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum SpawnClearance {
    /// No flight inside the separation cylinder around the entry point,
    /// and none in conflict with the entering flight (MVP's detection on
    /// that cylinder within the look-ahead, at its entry velocity): it
    /// enters with no loss of separation predicted. The safe default.
    #[default]
    ConflictFree,
    /// No flight inside the separation cylinder around the entry point
    /// only: a flight may enter already in conflict.
    Separated,
}

fn default_min_route_m() -> f64 {
    1000.0
}

/// `[traffic.sector]`: an NED box with an altitude band or layers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SectorSpec {
    /// North extent `[min, max]`, m.
    #[serde(deserialize_with = "quatvo_math::exact::array")]
    pub north_m: [f64; 2],
    /// East extent `[min, max]`, m.
    #[serde(deserialize_with = "quatvo_math::exact::array")]
    pub east_m: [f64; 2],
    /// Heights flown `[low, high]`, m up, drawn uniformly (give this or
    /// `layers_m`).
    #[serde(default, deserialize_with = "quatvo_math::exact::option")]
    pub altitude_band_m: Option<[f64; 2]>,
    /// Discrete flight levels, m up, one drawn per flight.
    #[serde(default)]
    pub layers_m: Vec<f64>,
}

/// `[[traffic.flows]]`: one flow of flights.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FlowSpec {
    /// Its name (a column of `flights.parquet`).
    pub name: String,
    /// Mean spawns per hour (a Poisson process).
    pub rate_per_hour: f64,
    /// Where flights enter (default "edge").
    #[serde(default)]
    pub origin: Region,
    /// Where they go (default "edge": another edge than the origin's).
    #[serde(default)]
    pub destination: Region,
    /// Speed range `[low, high]`, m/s, drawn uniformly.
    #[serde(deserialize_with = "quatvo_math::exact::array")]
    pub speed_m_s: [f64; 2],
}

/// A region of the sector: its boundary, or a horizontal box in it.
#[derive(Clone, Debug, PartialEq, Default, Serialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum Region {
    /// `"edge"`: a point on the sector's boundary.
    #[default]
    #[serde(serialize_with = "edge_word")]
    #[schemars(with = "String")]
    Edge,
    /// `{ north_m = [min, max], east_m = [min, max] }`, within the sector.
    Box {
        /// North extent, m.
        north_m: [f64; 2],
        /// East extent, m.
        east_m: [f64; 2],
    },
}

fn edge_word<S: serde::Serializer>(s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str("edge")
}

/// What a region is, for the error of anything else.
const REGION_IS: &str = "a region is \"edge\" or { north_m = [min, max], east_m = [min, max] }";

impl<'de> Deserialize<'de> for Region {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(RegionVisitor)
    }
}

struct RegionVisitor;

/// `[min, max]` from exactly two numbers.
fn two<E: serde::de::Error>(v: Vec<f64>) -> Result<[f64; 2], E> {
    let n = v.len();
    v.try_into()
        .map_err(|_| E::invalid_length(n, &"an array of exactly 2 numbers `[min, max]`"))
}

impl<'de> serde::de::Visitor<'de> for RegionVisitor {
    type Value = Region;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(REGION_IS)
    }

    fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Region, E> {
        if v == "edge" {
            Ok(Region::Edge)
        } else {
            Err(E::custom(format!("`{v}`: {REGION_IS}")))
        }
    }

    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Region, A::Error> {
        use serde::de::Error;
        let (mut north_m, mut east_m) = (None, None);
        while let Some(key) = map.next_key::<String>()? {
            match key.as_str() {
                "north_m" => north_m = Some(two(map.next_value::<Vec<f64>>()?)?),
                "east_m" => east_m = Some(two(map.next_value::<Vec<f64>>()?)?),
                other => {
                    return Err(A::Error::custom(format!(
                        "unknown key `{other}`: {REGION_IS}"
                    )));
                }
            }
        }
        match (north_m, east_m) {
            (Some(north_m), Some(east_m)) => Ok(Region::Box { north_m, east_m }),
            _ => Err(A::Error::custom(format!(
                "a box needs both keys: {REGION_IS}"
            ))),
        }
    }
}

/// A traffic value out of range: the key (`traffic.flows[1].speed_m_s`)
/// and the problem.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("`{key}` {problem}")]
pub struct TrafficError {
    /// The key as written.
    pub key: String,
    /// What is wrong.
    pub problem: String,
}

fn bad(key: impl Into<String>, problem: impl Into<String>) -> TrafficError {
    TrafficError {
        key: key.into(),
        problem: problem.into(),
    }
}

/// One flight the traffic asks for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpawnRequest {
    /// Its flow (index into `flows`; `None`: listed in `spawns`).
    pub flow: Option<usize>,
    /// When it asks to enter, s.
    pub t_s: f64,
    /// Entry point, n-frame, m.
    pub origin_n: DVec3,
    /// Destination, n-frame, m (the same height).
    pub destination_n: DVec3,
    /// Its speed, m/s.
    pub speed_m_s: f64,
}

fn range(key: &str, r: [f64; 2], lo: f64, hi: f64) -> Result<(), TrafficError> {
    if !(r[0].is_finite() && r[1].is_finite()) {
        return Err(bad(key, "must be finite"));
    }
    if r[0] > r[1] {
        return Err(bad(key, "must be [low, high] with low ≤ high"));
    }
    if r[0] < lo || r[1] > hi {
        return Err(bad(key, format!("must lie within [{lo}, {hi}]")));
    }
    Ok(())
}

impl SectorSpec {
    fn validate(&self) -> Result<(), TrafficError> {
        let m = MAX_SECTOR_M;
        for (key, r) in [("north_m", self.north_m), ("east_m", self.east_m)] {
            let key = format!("traffic.sector.{key}");
            range(&key, r, -m, m)?;
            if r[1] - r[0] < 1.0 {
                return Err(bad(key, "must span at least 1 m"));
            }
        }
        match (&self.altitude_band_m, self.layers_m.is_empty()) {
            (Some(_), false) => Err(bad(
                "traffic.sector.layers_m",
                "and `altitude_band_m` are exclusive: give one",
            )),
            (None, true) => Err(bad(
                "traffic.sector.altitude_band_m",
                "or `layers_m` is needed: the heights flown",
            )),
            (Some(b), true) => range("traffic.sector.altitude_band_m", *b, -1e4, 1e5),
            (None, false) => self
                .layers_m
                .iter()
                .try_for_each(|h| range("traffic.sector.layers_m", [*h, *h], -1e4, 1e5)),
        }
    }

    /// The four edges, as (start, end) points (north, east), anticlockwise.
    fn edges(&self) -> [([f64; 2], [f64; 2]); 4] {
        let ([n0, n1], [e0, e1]) = (self.north_m, self.east_m);
        [
            ([n0, e0], [n1, e0]),
            ([n1, e0], [n1, e1]),
            ([n1, e1], [n0, e1]),
            ([n0, e1], [n0, e0]),
        ]
    }

    /// Whether (north, east) lies within the sector (its boundary
    /// included).
    #[must_use]
    pub fn contains(&self, north_m: f64, east_m: f64) -> bool {
        (self.north_m[0]..=self.north_m[1]).contains(&north_m)
            && (self.east_m[0]..=self.east_m[1]).contains(&east_m)
    }
}

impl Region {
    fn validate(&self, key: &str, sector: &SectorSpec) -> Result<(), TrafficError> {
        if let Region::Box { north_m, east_m } = self {
            range(
                &format!("{key}.north_m"),
                *north_m,
                sector.north_m[0],
                sector.north_m[1],
            )?;
            range(
                &format!("{key}.east_m"),
                *east_m,
                sector.east_m[0],
                sector.east_m[1],
            )?;
        }
        Ok(())
    }
}

impl TrafficSpec {
    /// Checks every key: the sector, each flow (a plain unique name, a rate
    /// in [0, 10⁶] per hour, speeds in (0, `MAX_SPEED_M_S`], regions
    /// within the sector), the duration in (0, a day], and at most
    /// [`MAX_FLIGHTS`] flights expected.
    ///
    /// # Errors
    /// The first key out of range, and why.
    pub fn validate(&self) -> Result<(), TrafficError> {
        let d = self.duration_s;
        if !(d > 0.0 && d <= MAX_DURATION_S) {
            return Err(bad(
                "traffic.duration_s",
                format!("must be in (0, {MAX_DURATION_S}] s"),
            ));
        }
        self.sector.validate()?;
        let diagonal = (self.sector.north_m[1] - self.sector.north_m[0])
            .hypot(self.sector.east_m[1] - self.sector.east_m[0]);
        let r = self.min_route_m;
        if !(r >= 0.0 && r < diagonal) {
            return Err(bad(
                "traffic.min_route_m",
                format!("must be in [0, {diagonal:.1}) m (the sector's diagonal)"),
            ));
        }
        if self.flows.is_empty() && self.spawns.is_empty() {
            return Err(bad(
                "traffic.flows",
                "must hold at least one flow, or `traffic.spawns` one flight",
            ));
        }
        for (i, sp) in self.spawns.iter().enumerate() {
            sp.validate(&format!("traffic.spawns[{i}]"), self)?;
        }
        let mut expected = 0.0;
        for (i, f) in self.flows.iter().enumerate() {
            let key = format!("traffic.flows[{i}]");
            f.validate(&key, &self.sector)?;
            if self.flows[..i].iter().any(|g| g.name == f.name) {
                return Err(bad(format!("{key}.name"), "is already another flow's name"));
            }
            expected += f.rate_per_hour * d / 3600.0;
        }
        expected += self.spawns.len() as f64;
        if expected > MAX_FLIGHTS {
            return Err(bad(
                "traffic.flows",
                format!("ask for {expected:.0} flights in all; at most {MAX_FLIGHTS:.0}"),
            ));
        }
        Ok(())
    }

    /// Every flight asked for, by time (then flow): each flow a Poisson
    /// process drawn from its own stream of `seed`, so adding a flow does
    /// not move another's flights.
    ///
    /// # Errors
    /// A flow whose regions give no route of `min_route_m` in 1,000 draws,
    /// or more than [`MAX_FLIGHTS`] flights drawn.
    pub fn schedule(&self) -> Result<Vec<SpawnRequest>, TrafficError> {
        self.validate()?;
        let mut all: Vec<SpawnRequest> = self
            .spawns
            .iter()
            .map(|sp| SpawnRequest {
                flow: None,
                t_s: sp.t_s,
                origin_n: DVec3::from_array(sp.origin_n_m),
                destination_n: DVec3::from_array(sp.destination_n_m),
                speed_m_s: sp.speed_m_s,
            })
            .collect();
        for (i, f) in self.flows.iter().enumerate() {
            let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
            rng.set_stream(i as u64 + 1);
            let rate_s = f.rate_per_hour / 3600.0;
            let mut t = 0.0;
            if rate_s <= 0.0 {
                continue;
            }
            loop {
                // 1 − U lies in (0, 1]: the logarithm is finite.
                let u: f64 = rng.random();
                t += -(1.0 - u).ln() / rate_s;
                if t >= self.duration_s {
                    break;
                }
                if all.len() as f64 >= MAX_FLIGHTS {
                    return Err(bad("traffic.flows", "drew more than 10^6 flights"));
                }
                all.push(self.request(i, f, t, &mut rng)?);
            }
        }
        // Stable: listed flights keep their order among equal times.
        all.sort_by(|a, b| a.t_s.total_cmp(&b.t_s).then(a.flow.cmp(&b.flow)));
        Ok(all)
    }

    fn request(
        &self,
        flow: usize,
        f: &FlowSpec,
        t_s: f64,
        rng: &mut ChaCha8Rng,
    ) -> Result<SpawnRequest, TrafficError> {
        let s = &self.sector;
        let height = if s.layers_m.is_empty() {
            let [lo, hi] = s.altitude_band_m.unwrap_or([0.0, 0.0]);
            lo + (hi - lo) * rng.random::<f64>()
        } else {
            s.layers_m[rng.random_range(0..s.layers_m.len())]
        };
        let speed = f.speed_m_s[0] + (f.speed_m_s[1] - f.speed_m_s[0]) * rng.random::<f64>();
        for _ in 0..ROUTE_ATTEMPTS {
            let (o, edge) = point(s, &f.origin, None, rng);
            let (d, _) = point(s, &f.destination, edge, rng);
            if (d[0] - o[0]).hypot(d[1] - o[1]) >= self.min_route_m {
                return Ok(SpawnRequest {
                    flow: Some(flow),
                    t_s,
                    origin_n: DVec3::new(o[0], o[1], -height),
                    destination_n: DVec3::new(d[0], d[1], -height),
                    speed_m_s: speed,
                });
            }
        }
        Err(bad(
            format!("traffic.flows[{flow}]"),
            format!(
                "gives no route of `traffic.min_route_m` = {} m in {ROUTE_ATTEMPTS} draws",
                self.min_route_m
            ),
        ))
    }
}

impl SpawnSpec {
    fn validate(&self, key: &str, t: &TrafficSpec) -> Result<(), TrafficError> {
        if !(self.t_s >= 0.0 && self.t_s < t.duration_s) {
            return Err(bad(
                format!("{key}.t_s"),
                "must be in [0, traffic.duration_s) s",
            ));
        }
        for (name, p) in [
            ("origin_n_m", self.origin_n_m),
            ("destination_n_m", self.destination_n_m),
        ] {
            let k = format!("{key}.{name}");
            if !p.iter().all(|x| x.is_finite()) || p[2].abs() > 1e5 {
                return Err(bad(k, "must be finite, with |down| ≤ 10^5 m"));
            }
            if !t.sector.contains(p[0], p[1]) {
                return Err(bad(k, "must lie within the sector"));
            }
        }
        let s = self.speed_m_s;
        if !(s > 0.0 && s <= crate::MAX_SPEED_M_S) {
            return Err(bad(
                format!("{key}.speed_m_s"),
                format!("must be in (0, {}] m/s", crate::MAX_SPEED_M_S),
            ));
        }
        Ok(())
    }
}

/// What [`is_plain_name`] asks, for messages.
pub const PLAIN_NAME_RULE: &str = "must be 1 to 64 characters of letters, digits, `-` and `_`";

/// Whether `name` is 1 to 64 ASCII letters, digits, `-` and `_`: a flow's
/// or an airspace's name, which name output columns and folders.
#[must_use]
pub fn is_plain_name(name: &str) -> bool {
    (1..=crate::config::MAX_NAME_BYTES).contains(&name.len())
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_".contains(c))
}

impl FlowSpec {
    fn validate(&self, key: &str, sector: &SectorSpec) -> Result<(), TrafficError> {
        if !is_plain_name(&self.name) {
            return Err(bad(format!("{key}.name"), PLAIN_NAME_RULE));
        }
        let r = self.rate_per_hour;
        if !(r.is_finite() && (0.0..=1e6).contains(&r)) {
            return Err(bad(
                format!("{key}.rate_per_hour"),
                "must be in [0, 10^6] flights per hour",
            ));
        }
        let sp = format!("{key}.speed_m_s");
        range(&sp, self.speed_m_s, 0.0, crate::MAX_SPEED_M_S)?;
        if self.speed_m_s[0] <= 0.0 {
            return Err(bad(sp, "must be positive"));
        }
        self.origin.validate(&format!("{key}.origin"), sector)?;
        self.destination
            .validate(&format!("{key}.destination"), sector)
    }
}

/// A point of `region` (north, east) and, on an edge, which edge; an edge
/// point avoids edge `not` (the origin's).
fn point(
    s: &SectorSpec,
    region: &Region,
    not: Option<usize>,
    rng: &mut ChaCha8Rng,
) -> ([f64; 2], Option<usize>) {
    match region {
        Region::Box { north_m, east_m } => {
            let n = north_m[0] + (north_m[1] - north_m[0]) * rng.random::<f64>();
            let e = east_m[0] + (east_m[1] - east_m[0]) * rng.random::<f64>();
            ([n, e], None)
        }
        Region::Edge => {
            let edges = s.edges();
            let len = |(a, b): ([f64; 2], [f64; 2])| (b[0] - a[0]).hypot(b[1] - a[1]);
            let weight = |i: usize| if Some(i) == not { 0.0 } else { len(edges[i]) };
            let total: f64 = (0..4).map(weight).sum();
            let mut u = total * rng.random::<f64>();
            let mut pick = 3;
            for i in 0..4 {
                if u < weight(i) {
                    pick = i;
                    break;
                }
                u -= weight(i);
            }
            if Some(pick) == not {
                pick = (pick + 1) % 4;
            }
            let (a, b) = edges[pick];
            let f = rng.random::<f64>();
            (
                [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])],
                Some(pick),
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(rate: f64) -> TrafficSpec {
        TrafficSpec {
            seed: 7,
            duration_s: 3600.0,
            min_route_m: 1000.0,
            spawn_clearance: SpawnClearance::default(),
            sector: SectorSpec {
                north_m: [0.0, 30_000.0],
                east_m: [0.0, 30_000.0],
                altitude_band_m: Some([90.0, 110.0]),
                layers_m: Vec::new(),
            },
            spawns: Vec::new(),
            flows: vec![FlowSpec {
                name: "a".into(),
                rate_per_hour: rate,
                origin: Region::Edge,
                destination: Region::Edge,
                speed_m_s: [35.0, 45.0],
            }],
        }
    }

    #[test]
    fn poisson_count_within_three_sigma_of_rate_times_duration() {
        // A Poisson process of 5,000/h over 1 h: 5,000 ± 3·√5,000 ≈ ± 212.
        let n = spec(5000.0).schedule().unwrap().len() as f64;
        assert!((n - 5000.0).abs() < 212.0, "{n}");
    }

    #[test]
    fn edge_points_lie_on_the_boundary_and_destinations_on_another_edge() {
        let s = spec(500.0);
        for r in s.schedule().unwrap() {
            for p in [r.origin_n, r.destination_n] {
                let on = [p.x, 30_000.0 - p.x, p.y, 30_000.0 - p.y]
                    .iter()
                    .any(|d| d.abs() < 1e-9);
                assert!(on && s.sector.contains(p.x, p.y), "{p}");
            }
            let route = (r.destination_n - r.origin_n).truncate().length();
            assert!(route >= 1000.0 && (35.0..=45.0).contains(&r.speed_m_s));
            assert!((90.0..=110.0).contains(&-r.origin_n.z));
            assert_eq!(r.origin_n.z, r.destination_n.z);
        }
    }

    #[test]
    fn bad_values_name_their_key() {
        let mut s = spec(f64::NAN);
        assert_eq!(
            s.validate().unwrap_err().key,
            "traffic.flows[0].rate_per_hour"
        );
        s = spec(1e6);
        s.duration_s = 86_400.0;
        assert_eq!(s.validate().unwrap_err().key, "traffic.flows");
        s = spec(10.0);
        s.sector.layers_m = vec![100.0];
        assert_eq!(s.validate().unwrap_err().key, "traffic.sector.layers_m");
    }
}
