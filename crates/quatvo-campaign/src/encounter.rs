//! One encounter: placing the intruder against the ownship's unequipped
//! path, and flying one arm of it to the early end.
//!
//! Placement (the primer's rule): fly the ownship with no avoidance and no
//! intruder to the drawn time of the closest approach t_c; there, at its
//! position P with velocity V, the intruder flies at the drawn speed on the
//! ownship's course turned by the approach angle, at the drawn climb rate,
//! and sits at P + h·ĥ + v·up, with ĥ the horizontal unit vector across the
//! horizontal relative velocity (on the drawn side). So at t_c the
//! horizontal separation is h and at its minimum (straight-line motion),
//! and the vertical separation is v: h and v are the miss distances at the
//! horizontal CPA, as in the MIT Lincoln Laboratory encounter models.
//!
//! The early end: once every intruder's range is opening and beyond the
//! guidance's own threat gate ([`quatvo_guidance::threat_range_m`]), it is
//! clear of the field's volumes for good (horizontally diverging beyond
//! DTHR: [`quatvo_sim::FieldVolumes::clear_for_good`], so the time in loss
//! of well clear is whole), and the ownship flies straight where its guidance points it (not avoiding,
//! its velocity within [`STRAIGHT_RAD`] of the desired direction: not
//! turning back to a goal it overshot), nothing the guidance does can bring
//! an intruder back within r_ps at constant velocity; the encounter ends
//! there. `tests/tests/campaign.rs` holds it to flying each encounter to
//! its end.

use crate::draw::{Draw, Intruder, Manoeuvre};
use crate::file::{Arm, IntrudersAvoid};
use glam::DVec3;
use quatvo_io::LoadScenario as _;
use quatvo_io::ScenarioFile;
use quatvo_io::scenario::{ObstacleSection, PlaneMode};
use quatvo_sim::{Metrics, Observer, SimConfig, SimError, Simulation, StepView};
use std::path::Path;

/// The base scenario of a campaign, read and parsed once, with every file
/// it names read once too: each encounter's configuration takes them from
/// memory, so what a campaign flies is what its digest is of, even if a
/// file is edited while it flies.
#[derive(Clone, Debug)]
pub struct Base {
    /// The scenario as read (its obstacles and further UAVs are dropped).
    pub raw: ScenarioFile,
    /// Its folder (for relative aircraft files).
    pub dir: std::path::PathBuf,
    /// The old key names the base file used (warnings).
    pub renamed: Vec<quatvo_io::scenario::RenamedKey>,
    /// SHA-256 of the base file's bytes as read.
    pub sha256: String,
    /// The files the base names, as it names them: (role, key, path as
    /// written, SHA-256 of the bytes read).
    pub named: Vec<(&'static str, String, String, String)>,
    /// Those files' bytes, by resolved path.
    frozen: quatvo_io::scenario::FrozenFiles,
    /// Whether the intruders avoid too (`geometry.intruders_avoid`): then
    /// each placed intruder flies as a further UAV ([`Base::intruder_uav`]).
    pub intruders_avoid: IntrudersAvoid,
}

impl Base {
    /// The base scenario at `path`.
    pub fn from_path(path: &Path) -> Result<Self, SimError> {
        let file = path.display().to_string();
        let bytes = quatvo_io::input::read_bytes(path, quatvo_io::input::MAX_TEXT_BYTES)?;
        let sha256 = crate::provenance::sha256_hex(&bytes);
        let text = quatvo_io::input::text_of(path, bytes)?;
        let parsed = ScenarioFile::parse(&text, &file)?;
        let dir = path.parent().unwrap_or(Path::new(".")).to_owned();
        let at = quatvo_io::scenario::InputDir::confined(Some(&dir));
        let (mut named, mut frozen) = (Vec::new(), quatvo_io::scenario::FrozenFiles::new());
        for (role, key, p) in parsed.scenario.named_files() {
            let bad = |problem: String| SimError::Invalid {
                file: file.clone(),
                key: key.clone(),
                problem,
            };
            let resolved = at.resolve(p).map_err(|e| bad(e.to_string()))?;
            let b = quatvo_io::input::read_bytes(&resolved, quatvo_io::input::MAX_TEXT_BYTES)
                .map_err(|e| bad(e.to_string()))?;
            named.push((
                role,
                key.clone(),
                p.to_owned(),
                crate::provenance::sha256_hex(&b),
            ));
            frozen.insert(resolved, b);
        }
        let mut raw = parsed.scenario;
        raw.obstacles.clear();
        raw.uavs.clear();
        let base = Self {
            raw,
            dir,
            renamed: parsed.renamed,
            sha256,
            named,
            frozen,
            intruders_avoid: IntrudersAvoid::None,
        };
        // Validated once here, with no intruder.
        SimConfig::from_file_in(&base.raw, &file, base.input_dir())?;
        Ok(base)
    }

    /// Checks that every arm's scenario validates (an arm's avoidance can
    /// be refused where the base's is not: `quatvo-well-clear` with a
    /// `separation.tcoa_s`), before any encounter is flown.
    pub fn check_arms(&self, arms: &[Arm]) -> Result<(), SimError> {
        for &arm in arms {
            let raw = self.arm_scenario(arm);
            SimConfig::from_file_in(&raw, &raw.name, self.input_dir())?;
        }
        Ok(())
    }

    /// Where the base's files come from: its folder, read once.
    fn input_dir(&self) -> quatvo_io::scenario::InputDir<'_> {
        quatvo_io::scenario::InputDir::frozen(Some(&self.dir), &self.frozen)
    }

    /// The scenario of one arm of one encounter: its intruder, its arm's
    /// avoidance, and the encounter's noise seed for the wind and sensing.
    #[must_use]
    pub fn scenario(&self, arm: Arm, draw: &Draw, intruders: &[ObstacleSection]) -> ScenarioFile {
        let mut raw = self.arm_scenario(arm);
        raw.name = format!("encounter-{}", draw.index);
        self.add_intruders(&mut raw, intruders);
        if let Some(w) = raw.wind.as_mut() {
            w.seed = draw.noise_seed;
        }
        if let Some(s) = raw.sensing.as_mut() {
            s.seed = draw.noise_seed ^ 0x5e15_0000;
        }
        raw
    }

    /// `intruders` into `raw`: as obstacles, or, when they avoid too, as
    /// further UAVs with `raw`'s avoidance and the key's responsibility.
    fn add_intruders(&self, raw: &mut ScenarioFile, intruders: &[ObstacleSection]) {
        use quatvo_io::scenario::ResponsibilityKey;
        raw.avoidance.responsibility = match self.intruders_avoid {
            IntrudersAvoid::None => {
                raw.obstacles = intruders.to_vec();
                return;
            }
            IntrudersAvoid::Full => ResponsibilityKey::Full,
            IntrudersAvoid::Reciprocal => ResponsibilityKey::Reciprocal,
        };
        let uavs = intruders.iter().enumerate();
        raw.uavs = uavs.map(|(k, o)| self.intruder_uav(k, o)).collect();
    }

    /// Placed intruder `k` (a constant-velocity `o`) as a UAV of the base's
    /// airframe: at `o`'s start, its body x along `o`'s velocity (no
    /// angle of attack or sideslip: the base's ownship starts so too), at
    /// `o`'s speed, to a goal along that line farther than the run can fly.
    #[must_use]
    pub fn intruder_uav(&self, k: usize, o: &ObstacleSection) -> quatvo_io::scenario::UavSection {
        let p0 = start_n(o);
        let v = DVec3::from_array(o.velocity_n_m_s.unwrap_or_default());
        let speed = v.length();
        let u = v.try_normalize().unwrap_or(DVec3::X);
        let (course, climb) = (u.y.atan2(u.x), (-u.z).asin());
        let q_nb = glam::DQuat::from_euler(glam::EulerRot::ZYX, course, climb, 0.0);
        let far_m = 2.0 * speed * self.raw.time.duration_s + 10_000.0;
        let mut aircraft = self.raw.aircraft.clone();
        aircraft.position_n_m = p0.to_array();
        aircraft.velocity_b_m_s = [speed, 0.0, 0.0];
        aircraft.attitude = [q_nb.w, q_nb.x, q_nb.y, q_nb.z];
        aircraft.rates_b_rad_s = [0.0; 3];
        quatvo_io::scenario::UavSection {
            name: format!("intruder{}", k + 1),
            aircraft,
            goal: quatvo_io::scenario::GoalSection {
                position_n_m: (p0 + u * far_m).to_array(),
                arrival_radius_m: self.raw.goal.arrival_radius_m,
                speed_m_s: speed,
            },
        }
    }

    /// The base with `arm`'s avoidance (and nothing else changed).
    #[must_use]
    pub fn arm_scenario(&self, arm: Arm) -> ScenarioFile {
        let mut raw = self.raw.clone();
        match arm {
            Arm::None => raw.avoidance.enabled = false,
            Arm::Quatvo => {}
            Arm::QuatvoStraight => {
                raw.avoidance.intent = quatvo_io::scenario::IntentKey::Straight;
            }
            Arm::QuatvoWellClear => {
                raw.avoidance.protect = quatvo_io::scenario::ProtectKey::WellClear;
            }
            Arm::QuatvoTurnBuffer => raw.avoidance.turn_buffer = true,
            Arm::QuatvoPlanesWhenTurning => raw.avoidance.vertical_when_turning = false,
            Arm::QuatvoResume => {
                raw.avoidance.mode_logic = quatvo_io::scenario::ModeLogicKey::ResumeWhenClear;
            }
            Arm::QuatvoVertical => vertical(&mut raw),
            Arm::QuatvoVerticalResume | Arm::QuatvoVerticalResumeLevel => {
                vertical(&mut raw);
                raw.avoidance.mode_logic = quatvo_io::scenario::ModeLogicKey::ResumeWhenClear;
                raw.avoidance.level_off = arm == Arm::QuatvoVerticalResumeLevel;
            }
            Arm::QuatvoLevel => raw.avoidance.level_off = true,
            Arm::QuatvoBounded => bounded(&mut raw),
            Arm::QuatvoVerticalBounded => {
                vertical(&mut raw);
                raw.avoidance.mode_logic = quatvo_io::scenario::ModeLogicKey::ResumeWhenClear;
                bounded(&mut raw);
            }
            Arm::QuatvoVerticalLevel => {
                vertical(&mut raw);
                raw.avoidance.level_off = true;
            }
            Arm::QuatvoWellClearResume => {
                raw.avoidance.protect = quatvo_io::scenario::ProtectKey::WellClear;
                raw.avoidance.mode_logic = quatvo_io::scenario::ModeLogicKey::ResumeWhenClear;
            }
            // The baselines take every intruder in range at once.
            Arm::Orca | Arm::OrcaPlain | Arm::TcasLike | Arm::External => {
                raw.avoidance.decision = quatvo_io::scenario::DecisionKey::AllThreats;
            }
            // The scenario's own MVP decision (`decision = "mvp"`).
            Arm::Mvp => raw.avoidance.decision = quatvo_io::scenario::DecisionKey::Mvp,
            Arm::Fixed(delta) => {
                raw.avoidance.plane_mode = PlaneMode::Fixed;
                raw.avoidance.fixed_plane_deg = Some(delta.to_degrees());
            }
            Arm::Paper => as_printed(&mut raw),
        }
        raw
    }

    /// `raw` validated, its files read from the base's folder as frozen.
    pub(crate) fn config(&self, raw: &ScenarioFile) -> Result<SimConfig, SimError> {
        SimConfig::from_file_in(raw, &raw.name, self.input_dir())
    }
}

/// The vertical plane alone, updated (D55): `planes_deg = [90]`.
fn vertical(raw: &mut ScenarioFile) {
    raw.avoidance.plane_mode = PlaneMode::Updated;
    raw.avoidance.planes_deg = vec![90.0];
}

/// The base's vertical bound, or [`ARM_VERTICAL_BOUND_M`] where it has
/// none (D57).
fn bounded(raw: &mut ScenarioFile) {
    raw.avoidance
        .vertical_bound_m
        .get_or_insert(ARM_VERTICAL_BOUND_M);
}

/// The vertical bound of the arms `quatvo-bounded` and
/// `quatvo-vertical-bounded` where the base gives none, m: on 10⁴
/// encounters of (c), the smallest of 100, 150 and 200 m beyond which
/// D56's level-off, tried there alone, left the vertical plane with the
/// resume logic no more NMACs than without it (docs/deviations.md D57).
pub const ARM_VERTICAL_BOUND_M: f64 = 200.0;

/// The paper's method as printed (`scenarios/paper/sim1.toml`): the range
/// gate d_safe alone, the instantaneous VO, skid-to-turn with the paper's
/// e-frame, one obstacle at a time, the paper's four planes updated.
fn as_printed(raw: &mut ScenarioFile) {
    let a = &mut raw.avoidance;
    a.lookahead_time_s = 0.0;
    a.kinodynamic = false;
    a.decision = quatvo_io::scenario::DecisionKey::MostUrgent;
    a.plane_mode = PlaneMode::Updated;
    a.planes_deg = vec![0.0, 45.0, -45.0, 90.0];
    a.protect = quatvo_io::scenario::ProtectKey::Sphere;
    a.intent = quatvo_io::scenario::IntentKey::Straight;
    raw.guidance.bank_to_turn = false;
    raw.guidance.destination_frame = quatvo_io::scenario::FrameKey::ShortestArc;
}

/// The intruders of `draw`, placed against the unequipped ownship.
pub fn place(base: &Base, draw: &Draw) -> Result<Vec<ObstacleSection>, SimError> {
    let cfg = base.config(&base.scenario(Arm::None, draw, &[]))?;
    let t_c = last_cpa_time(draw);
    check_cpa_time(base, &cfg, t_c)?;
    let mut sim = Simulation::new(&cfg)?;
    let own = to_cpa_time(&mut sim, t_c)?;
    settled(base, draw, intruders_at(&own, draw))
}

/// `intruders` as placed, or, when they avoid too, each one's start moved
/// so that its plant flown alone and unequipped (as the `none` arm flies
/// it) is at the drawn CPA point at its CPA time: the start is trimmed
/// flight by no more than the base's ownship's is, and in still or steady
/// air a flight moved is the same flight.
fn settled(
    base: &Base,
    draw: &Draw,
    intruders: Vec<ObstacleSection>,
) -> Result<Vec<ObstacleSection>, SimError> {
    if base.intruders_avoid.is_none() {
        return Ok(intruders);
    }
    let drawn = draw.all_intruders();
    let mut out = Vec::with_capacity(intruders.len());
    for (k, (o, d)) in intruders.iter().zip(&drawn).enumerate() {
        let mut raw = base.scenario(Arm::None, draw, &[]);
        let uav = base.intruder_uav(k, o);
        (raw.aircraft, raw.goal) = (uav.aircraft, uav.goal);
        let mut sim = Simulation::new(&base.config(&raw)?)?;
        let flown = to_cpa_time(&mut sim, d.time_to_cpa_s)?;
        let v = DVec3::from_array(o.velocity_n_m_s.unwrap_or_default());
        let p_c = start_n(o) + v * d.time_to_cpa_s;
        let shift = p_c - flown.at(d.time_to_cpa_s).0;
        out.push(ObstacleSection::constant(
            (start_n(o) + shift).to_array(),
            v.to_array(),
        ));
    }
    Ok(out)
}

/// The latest CPA time of the encounter's intruders, s.
fn last_cpa_time(draw: &Draw) -> f64 {
    (draw.all_intruders().iter()).fold(draw.time_to_cpa_s, |t, i| t.max(i.time_to_cpa_s))
}

/// Every CPA time must fall within the base scenario's duration.
fn check_cpa_time(base: &Base, cfg: &SimConfig, t_c: f64) -> Result<(), SimError> {
    if t_c < cfg.time().spec.duration_s {
        return Ok(());
    }
    Err(SimError::Invalid {
        file: base.raw.name.clone(),
        key: "geometry.time_to_cpa_s".into(),
        problem: format!(
            "{t_c:.2} s is not within the base scenario's duration ({} s)",
            cfg.time().spec.duration_s
        ),
    })
}

/// Flies the unequipped ownship (no intruder) until a sample at or past
/// the CPA time, so that [`Track::at`] interpolates there instead of
/// holding the sample before it (a step's view shows the state at the
/// step's start: stepping while the clock is before t_c stops one sample
/// short, up to V·dt off, 0.4 m at 10 ms).
fn to_cpa_time(sim: &mut Simulation, t_c: f64) -> Result<Track, SimError> {
    let mut own = Track::default();
    while own.samples.last().is_none_or(|s| s.0 < t_c) && !sim.finished() {
        sim.step(&mut [&mut own])?;
    }
    Ok(own)
}

/// The intruders of `draw` against the unequipped track `own`.
fn intruders_at(own: &Track, draw: &Draw) -> Vec<ObstacleSection> {
    draw.all_intruders()
        .iter()
        .map(|i| intruder_at(own, i))
        .collect()
}

/// One intruder against the unequipped track `own`: at its CPA time it is
/// where the draw puts it, flying the drawn course, speed and climb; before
/// that, straight, or with its manoeuvre ([`manoeuvring`]).
fn intruder_at(own: &Track, draw: &Intruder) -> ObstacleSection {
    let t_c = draw.time_to_cpa_s;
    let (p, v) = own.at(t_c);
    let course = v.y.atan2(v.x) + draw.approach_angle_rad;
    let s = draw.intruder_speed_m_s;
    let v_i = DVec3::new(s * course.cos(), s * course.sin(), -draw.intruder_climb_m_s);
    let w = DVec3::new(v_i.x - v.x, v_i.y - v.y, 0.0);
    // Across the relative track (across the ownship's when they fly alike).
    let along = w
        .try_normalize()
        .or(DVec3::new(v.x, v.y, 0.0).try_normalize())
        .unwrap_or(DVec3::X);
    let across = DVec3::new(-along.y, along.x, 0.0) * draw.side;
    let p_c = p + across * draw.horizontal_miss_m + DVec3::new(0.0, 0.0, -draw.vertical_miss_m);
    manoeuvring(p_c, v_i, t_c, &draw.manoeuvre).unwrap_or_else(|| {
        let p0 = p_c - v_i * t_c;
        ObstacleSection::constant(p0.to_array(), v_i.to_array())
    })
}

/// The intruder that is at `p_c` with velocity `v_c` at `t_c` after
/// manoeuvre `m`: `m.before_cpa_s` of one fly-by arc ending there, from
/// the velocity it had before (course `ψ − ω·D`, climb `c − Δc`), as three
/// waypoints whose corner the arc cuts (`quatvo_sim::Motion::Waypoints`,
/// arc rate θ/D for the angle θ between the two velocities). `None` when
/// the manoeuvre turns through less than 10⁻⁹ rad.
fn manoeuvring(p_c: DVec3, v_c: DVec3, t_c: f64, m: &Manoeuvre) -> Option<ObstacleSection> {
    let d = m.before_cpa_s;
    let course = v_c.y.atan2(v_c.x) - m.turn_rate_rad_s * d;
    let speed_h = v_c.x.hypot(v_c.y);
    let v_b = DVec3::new(
        speed_h * course.cos(),
        speed_h * course.sin(),
        v_c.z + m.climb_change_m_s,
    );
    let (u1, u2) = (v_b.try_normalize()?, v_c.try_normalize()?);
    let theta = u1.dot(u2).clamp(-1.0, 1.0).acos();
    if !(d > 0.0 && theta > 1e-9) {
        return None;
    }
    let rate = theta / d;
    let lead = v_b.length() / rate * (0.5 * theta).tan();
    let corner = p_c - u2 * lead;
    let t_corner = t_c - d + lead / v_b.length();
    // Legs at least twice the lead (the arc needs half of each), the first
    // starting at or before t = 0.
    let t0 = (t_corner - (2.0 * lead + 1.0) / v_b.length()).min(0.0);
    let p0 = corner - v_b * (t_corner - t0);
    let out_s = (2.0 * lead + 1.0) / v_c.length() + 1e4;
    let p2 = corner + v_c * out_s;
    let row = |t: f64, p: DVec3| [t, p.x, p.y, p.z];
    Some(ObstacleSection {
        waypoints_s_m: Some(vec![
            row(t0, p0),
            row(t_corner, corner),
            row(t_corner + out_s, p2),
        ]),
        turn_rate_deg_s: Some(rate.to_degrees()),
        ..ObstacleSection::default()
    })
}

/// Whether any placed intruder starts within the ownship's alerting
/// range: the base's d_safe, the paper's range gate (and so within r_ps
/// too). The field starts an encounter outside the alerting volume; such a
/// draw is drawn again (`crate::draw::redraw`, docs/campaigns.md).
#[must_use]
pub fn starts_inside(base: &Base, intruders: &[ObstacleSection]) -> bool {
    let own = DVec3::from_array(base.raw.aircraft.position_n_m);
    intruders
        .iter()
        .any(|o| own.distance(start_n(o)) <= base.raw.avoidance.safe_distance_m)
}

/// Whether any intruder placed for `draw` starts in loss of DO-365 well
/// clear with the ownship: [`quatvo_sim::FieldVolumes::lowc`] of the
/// base's `[separation]` at t = 0, as the summary scores it.
pub fn starts_in_lowc(
    base: &Base,
    draw: &Draw,
    intruders: &[ObstacleSection],
) -> Result<bool, SimError> {
    let cfg = base.config(&base.scenario(Arm::None, draw, intruders))?;
    let sim = Simulation::new(&cfg)?;
    let Some(own) = sim.state(0) else {
        return Ok(false);
    };
    let (p, v) = (own.p_n, own.v_n());
    let obstacles = cfg
        .obstacles()
        .iter()
        .map(|o| o.at(0.0))
        .map(|s| (s.p_n, s.v_n));
    let uavs = (1..cfg.uavs().len()).filter_map(|j| sim.state(j).map(|s| (s.p_n, s.v_n())));
    Ok(obstacles
        .chain(uavs)
        .any(|(q, w)| cfg.volumes().lowc(q - p, w - v)))
}

/// Where a placed intruder is at t = 0: its position, or its first
/// waypoint extrapolated back along the first leg.
fn start_n(o: &ObstacleSection) -> DVec3 {
    if let Some(p) = o.position_n_m {
        return DVec3::from_array(p);
    }
    let w = o.waypoints_s_m.as_deref().unwrap_or_default();
    let (Some(a), Some(b)) = (w.first(), w.get(1)) else {
        return DVec3::splat(f64::INFINITY);
    };
    let (pa, pb) = (DVec3::new(a[1], a[2], a[3]), DVec3::new(b[1], b[2], b[3]));
    pa - (pb - pa) / (b[0] - a[0]) * a[0]
}

/// [`place`] and the `none` arm's [`fly`] (with the early end) in one
/// simulation: the unequipped ownship does not see the intruders, so its
/// flight to the CPA time is the `none` arm's; its steps are replayed to the
/// same observers against the placed intruders, and the flight goes on
/// from there. The outcome is the one [`fly`] gives, bit for bit
/// (`tests/tests/campaign.rs`), for one simulation less per encounter.
/// `None` when an intruder would start within the alerting range
/// ([`starts_inside`]): the draw is refused before it is flown.
pub fn place_and_fly_none(
    base: &Base,
    draw: &Draw,
) -> Result<Option<(Vec<ObstacleSection>, Outcome)>, SimError> {
    let intruder_free = base.config(&base.scenario(Arm::None, draw, &[]))?;
    let mut sim = Simulation::new(&intruder_free)?;
    let t_c = last_cpa_time(draw);
    check_cpa_time(base, &intruder_free, t_c)?;
    let mut own = to_cpa_time(&mut sim, t_c)?;
    let intruders = settled(base, draw, intruders_at(&own, draw))?;
    if starts_inside(base, &intruders) {
        return Ok(None);
    }
    if !base.intruders_avoid.is_none() {
        // Intruders that are UAVs fly with the ownship: no replay.
        let none = fly(base, Arm::None, draw, &intruders, true)?;
        return Ok(Some((intruders, none)));
    }
    let cfg = base.config(&base.scenario(Arm::None, draw, &intruders))?;
    let g = cfg.ownship().guidance();
    let mut metrics = Metrics::new(&cfg);
    let mut watch = Watch::new(g, *cfg.volumes());
    let obstacles = cfg.obstacles();
    let mut states = Vec::with_capacity(obstacles.len());
    let mut k = 0;
    loop {
        if k == own.views.len() {
            sim.step(&mut [&mut own])?;
        }
        let seen = own.views[k];
        // The replayed view has no guidance command: give the watch the
        // decision the step saw.
        if let Some((avoiding, d)) = seen.guided {
            (watch.avoiding, watch.desired_q_nd) = (avoiding, Some(d));
        }
        states.clear();
        states.extend(obstacles.iter().map(|o| o.at(seen.t_s)));
        replay(&seen, obstacles, &states, &mut [&mut metrics, &mut watch])?;
        k += 1;
        if seen.last || watch.all_clear {
            // The plant moved on after every step but the last.
            let end = if seen.last {
                seen.state.p_n
            } else if k < own.views.len() {
                own.views[k].state.p_n
            } else {
                sim.state(0).map_or(seen.state.p_n, |x| x.p_n)
            };
            let outcome = outcome(&metrics, &watch, end, g.goal_n, draw.time_to_cpa_s);
            return Ok(Some((intruders, outcome)));
        }
    }
}

/// Shows one recorded step to `observers`, with `obstacles` and their
/// states at the step (`states`).
fn replay(
    s: &Seen,
    obstacles: &[quatvo_sim::ObstacleTrack],
    states: &[quatvo_guidance::ObstacleState],
    observers: &mut [&mut dyn Observer],
) -> Result<(), SimError> {
    let (p, v) = ([Some(s.state.p_n)], [Some(s.state.v_n())]);
    let view = StepView {
        t_s: s.t_s,
        step: s.step,
        record_due: s.record_due,
        uav: 0,
        state: &s.state,
        wind_n: s.wind_n,
        applied: &s.applied,
        attitude: None,
        command: None,
        obstacles,
        obstacle_states: states,
        uav_positions_n: &p,
        uav_velocities_n: &v,
        arrived: s.arrived,
        last: s.last,
    };
    for o in observers.iter_mut() {
        o.on_step(&view)?;
    }
    Ok(())
}

/// The ownship's states, linearly interpolated, and each step's view (to
/// replay against the intruder once it is placed).
#[derive(Default)]
struct Track {
    samples: Vec<(f64, DVec3, DVec3)>,
    views: Vec<Seen>,
}

/// What a step showed of the (only) UAV, owned.
#[derive(Clone, Copy)]
struct Seen {
    t_s: f64,
    step: u64,
    record_due: bool,
    state: quatvo_dynamics::AircraftState,
    wind_n: DVec3,
    applied: quatvo_dynamics::StepReport,
    arrived: bool,
    last: bool,
    /// [`guided`]: the guidance decision the step saw.
    guided: Option<(bool, glam::DQuat)>,
}

impl Track {
    fn at(&self, t: f64) -> (DVec3, DVec3) {
        let k = self
            .samples
            .partition_point(|s| s.0 <= t)
            .clamp(1, self.samples.len().max(1));
        let (a, b) = (
            self.samples[k.saturating_sub(1)],
            self.samples[k.min(self.samples.len() - 1)],
        );
        let f = if b.0 > a.0 {
            (t - a.0) / (b.0 - a.0)
        } else {
            0.0
        };
        (a.1.lerp(b.1, f), a.2.lerp(b.2, f))
    }
}

impl Observer for Track {
    fn on_step(&mut self, v: &StepView<'_>) -> Result<(), SimError> {
        if v.uav == 0 {
            self.samples.push((v.t_s, v.state.p_n, v.state.v_n()));
            self.views.push(Seen {
                t_s: v.t_s,
                step: v.step,
                record_due: v.record_due,
                state: *v.state,
                wind_n: v.wind_n,
                applied: *v.applied,
                arrived: v.arrived,
                last: v.last,
                guided: guided(v),
            });
        }
        Ok(())
    }
}

/// What one arm of one encounter gave (a row of runs.parquet, less the
/// draw).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Outcome {
    /// 3-D minimum separation, m.
    pub min_separation_m: f64,
    /// When, s.
    pub cpa_time_s: f64,
    /// Minimum horizontal separation, m.
    pub min_horizontal_m: f64,
    /// Minimum vertical separation |Δz|, m.
    pub min_vertical_m: f64,
    /// Vertical separation at that moment, m (positive: the intruder
    /// above).
    pub vertical_at_horizontal_cpa_m: f64,
    /// The separation dropped below r_ps.
    pub los: bool,
    /// The avoidance mode was entered at least once.
    pub alert: bool,
    /// Mode switches.
    pub mode_switches: u32,
    /// Share of the flown time with a command clipped.
    pub saturation_share: f64,
    /// Whether it arrived (before the early end).
    pub arrived: bool,
    /// When the encounter ended (arrival, early end or duration), s.
    pub end_time_s: f64,
    /// Path length flown, m.
    pub path_length_m: f64,
    /// Distance from the goal at the end, m.
    pub remaining_m: f64,
    /// Whether the physical limit (`quatvo_sim::limit`) called every
    /// threat avoidable when this arm was first warned of it (`None`: it
    /// was never warned).
    pub avoidable: Option<bool>,
    /// That limit's margin: the best possible miss minus r_ps, m
    /// (negative: unavoidable by that much).
    pub avoidable_margin_m: Option<f64>,
    /// A near mid-air collision (the base's `[separation]` cylinder).
    pub nmac: bool,
    /// A loss of DAA well clear (DO-365, as DAIDALUS defines it).
    pub lowc: bool,
    /// Time in loss of well clear, s.
    pub lowc_time_s: f64,
    /// How long before the drawn CPA the arm first alerted, s (negative:
    /// after it; `None`: no alert).
    pub first_alert_before_cpa_s: Option<f64>,
    /// The ownship's height excursions from its starting height over the
    /// flight as flown (to arrival, the early end or the duration), on
    /// the true state at every plant step, m (each ≥ 0).
    pub excursion: Excursion,
}

/// How far the ownship's height and airspeed went from its start, on the
/// true state at every plant step of the flight as flown.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Excursion {
    /// The greatest height above the starting height, m (≥ 0).
    pub max_climb_m: f64,
    /// The greatest depth below the starting height, m (≥ 0).
    pub max_descent_m: f64,
    /// The greatest airspeed (relative to the air, gusts included), m/s.
    pub max_airspeed_m_s: f64,
    /// With the base's `[terrain]`, the smallest height above its ground,
    /// m (zero or less: the flight reached the ground), as the simulator's
    /// separation observer takes it; `None` without terrain.
    pub min_height_m: Option<f64>,
}

impl Excursion {
    /// With the state `x` in the wind `wind_n` (n-frame, m/s), for the
    /// starting height `start_z_m` (NED z, m).
    fn observe(&mut self, x: &quatvo_dynamics::AircraftState, wind_n: DVec3, start_z_m: f64) {
        let up = start_z_m - x.p_n.z;
        self.max_climb_m = self.max_climb_m.max(up);
        self.max_descent_m = self.max_descent_m.max(-up);
        let air = quatvo_dynamics::air_velocity_b(x, wind_n).length();
        self.max_airspeed_m_s = self.max_airspeed_m_s.max(air);
    }

    /// Whether the flight reached the ground (`None` without terrain).
    #[must_use]
    pub fn ground_collision(&self) -> Option<bool> {
        self.min_height_m.map(|h| h <= 0.0)
    }
}

impl Outcome {
    /// The outcome of an encounter that was not flown (a failed
    /// encounter's rows: written as nulls, counted nowhere).
    pub const NOT_FLOWN: Self = Self {
        min_separation_m: 0.0,
        cpa_time_s: 0.0,
        min_horizontal_m: 0.0,
        min_vertical_m: 0.0,
        vertical_at_horizontal_cpa_m: 0.0,
        los: false,
        alert: false,
        mode_switches: 0,
        saturation_share: 0.0,
        arrived: false,
        end_time_s: 0.0,
        path_length_m: 0.0,
        remaining_m: 0.0,
        avoidable: None,
        avoidable_margin_m: None,
        nmac: false,
        lowc: false,
        lowc_time_s: 0.0,
        first_alert_before_cpa_s: None,
        excursion: Excursion {
            max_climb_m: 0.0,
            max_descent_m: 0.0,
            max_airspeed_m_s: 0.0,
            min_height_m: None,
        },
    };
}

/// Flies one arm of one encounter to its early end (or to arrival, or the
/// base scenario's duration), with `early_end` off to the end.
pub fn fly(
    base: &Base,
    arm: Arm,
    draw: &Draw,
    intruders: &[ObstacleSection],
    early_end: bool,
) -> Result<Outcome, SimError> {
    fly_with(base, (arm, ""), draw, intruders, early_end, None)
}

/// [`fly`] of the arm `(arm, name)`, an external arm's source made by
/// `external`.
pub fn fly_with(
    base: &Base,
    (arm, name): (Arm, &str),
    draw: &Draw,
    intruders: &[ObstacleSection],
    early_end: bool,
    external: Option<&crate::external::ExternalArms>,
) -> Result<Outcome, SimError> {
    let cfg = base.config(&base.scenario(arm, draw, intruders))?;
    let g = cfg.ownship().guidance();
    let sim = with_sources(base, (arm, name), Simulation::new(&cfg)?, &cfg, external)?;
    let flight = Flight {
        metrics: Metrics::new(&cfg),
        watch: Watch::new(g, *cfg.volumes()),
        sim,
    };
    flight.finish(g.goal_n, draw.time_to_cpa_s, early_end)
}

/// A flight under way: the simulation and its two observers.
pub(crate) struct Flight {
    pub(crate) sim: Simulation,
    pub(crate) metrics: Metrics,
    pub(crate) watch: Watch,
}

impl Flight {
    /// One plant step; whether the flight ends there (the run's end, or
    /// with `early_end` every obstacle past and clear).
    pub(crate) fn step(&mut self, early_end: bool) -> Result<bool, SimError> {
        let done = self.sim.step(&mut [&mut self.metrics, &mut self.watch])?;
        Ok(done || (early_end && self.watch.all_clear))
    }

    /// Flies on to the end; the outcome for the goal `goal` and the CPA
    /// time `t_c`.
    pub(crate) fn finish(
        mut self,
        goal: DVec3,
        t_c: f64,
        early_end: bool,
    ) -> Result<Outcome, SimError> {
        while !self.step(early_end)? {}
        Ok(self.outcome(goal, t_c))
    }

    /// The outcome so far.
    pub(crate) fn outcome(&self, goal: DVec3, t_c: f64) -> Outcome {
        let end_p = self.sim.state(0).map_or(DVec3::ZERO, |x| x.p_n);
        outcome(&self.metrics, &self.watch, end_p, goal, t_c)
    }
}

/// `sim` with the velocity source of `arm` (named `name`), if it has one,
/// given to every UAV of `cfg` (the ownship, and intruders that avoid too).
pub(crate) fn with_sources(
    base: &Base,
    arm: (Arm, &str),
    mut sim: Simulation,
    cfg: &SimConfig,
    external: Option<&crate::external::ExternalArms>,
) -> Result<Simulation, SimError> {
    for (u, uav) in cfg.uavs().iter().enumerate() {
        if let Some(source) = source_for(base, arm, uav.guidance(), external)? {
            sim = sim.with_velocity_source(u, source);
        }
    }
    Ok(sim)
}

/// The velocity source `arm` (named `name`) installs, if any.
pub(crate) fn source_for(
    base: &Base,
    (arm, name): (Arm, &str),
    g: &quatvo_guidance::GuidanceConfig,
    external: Option<&crate::external::ExternalArms>,
) -> Result<Option<Box<dyn quatvo_guidance::VelocitySource>>, SimError> {
    let horizon_s = g.lookahead_time_s.max(10.0);
    Ok(match arm {
        Arm::Orca => Some(Box::new(crate::orca::Orca::fair(g, horizon_s))),
        Arm::OrcaPlain => Some(Box::new(crate::orca::Orca::plain(horizon_s, g.period_s))),
        Arm::TcasLike => Some(Box::new(crate::vertical::VerticalRule::with_floor(
            g.altitude_floor.and_then(|f| f.decision_floor()),
        ))),
        Arm::External => Some(external_source(base, name, g, external)?),
        _ => None,
    })
}

/// The source of the external arm `name`, from `external`.
fn external_source(
    base: &Base,
    name: &str,
    g: &quatvo_guidance::GuidanceConfig,
    external: Option<&crate::external::ExternalArms>,
) -> Result<Box<dyn quatvo_guidance::VelocitySource>, SimError> {
    let made = match external {
        Some(x) => (x.make)(name, g),
        None => Err("it is flown only where its source is given (from Python)".into()),
    };
    made.map_err(|problem| SimError::Invalid {
        file: base.raw.name.clone(),
        key: format!("arms: {name}"),
        problem,
    })
}

/// The outcome from the observers of a flight that ended at `end_p`.
fn outcome(metrics: &Metrics, watch: &Watch, end_p: DVec3, goal: DVec3, t_c: f64) -> Outcome {
    let s = metrics.summary();
    Outcome {
        min_separation_m: s.min_separation_m.unwrap_or(f64::INFINITY),
        cpa_time_s: s.min_separation_time_s.unwrap_or(0.0),
        min_horizontal_m: watch.min_h,
        min_vertical_m: watch.min_v,
        vertical_at_horizontal_cpa_m: watch.v_at_min_h,
        los: s.conflict,
        alert: !s.avoidance_intervals_s.is_empty(),
        mode_switches: s.mode_switches,
        saturation_share: if s.sim_time_s > 0.0 {
            s.saturated_time_s / s.sim_time_s
        } else {
            0.0
        },
        arrived: s.arrival_time_s.is_some(),
        end_time_s: own_end_s(&s),
        path_length_m: watch.path_m,
        remaining_m: (end_p - goal).length(),
        avoidable: s.avoidable,
        avoidable_margin_m: s.avoidable_margin_m,
        nmac: s.nmac,
        lowc: s.lowc,
        lowc_time_s: s.lowc_time_s,
        first_alert_before_cpa_s: s.avoidance_intervals_s.first().map(|i| t_c - i[0]),
        excursion: Excursion {
            min_height_m: metrics.min_height_m(0),
            ..watch.excursion
        },
    }
}

/// When the ownship's flight ended, s: the run's end, or, when other UAVs
/// fly on (intruders that avoid too), its arrival if it arrived.
fn own_end_s(s: &quatvo_sim::Summary) -> f64 {
    match s.arrival_time_s {
        Some(t) if s.uavs.len() > 1 => t,
        _ => s.sim_time_s,
    }
}

/// The step's latest guidance decision: avoiding, and the desired frame
/// q_nd (its x axis is rotated out only when the early end asks).
fn guided(v: &StepView<'_>) -> Option<(bool, glam::DQuat)> {
    v.command.map(|c| (c.avoiding, c.desired.q_n))
}

/// How close the ownship's velocity must be to the direction its guidance
/// points it for the early end to call it straight: 5°.
pub const STRAIGHT_RAD: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// Watches the first UAV against every obstacle: the horizontal CPA, the
/// path length, and whether every obstacle is past and clear.
#[derive(Clone)]
pub(crate) struct Watch {
    /// The last guidance decision: avoiding, and the desired frame q_nd.
    avoiding: bool,
    desired_q_nd: Option<glam::DQuat>,
    safe_distance_m: f64,
    protected_radius_m: f64,
    lookahead_s: f64,
    /// The cylinder the guidance also protects (its gate's radius).
    protect: Option<quatvo_guidance::ProtectedCylinder>,
    /// The field's volumes, which the end waits to be clear of for good.
    volumes: quatvo_sim::FieldVolumes,
    prev: Vec<f64>,
    last_p: Option<DVec3>,
    path_m: f64,
    /// The ownship's starting height (NED z, m) and its excursions.
    start_z_m: Option<f64>,
    excursion: Excursion,
    min_h: f64,
    min_v: f64,
    v_at_min_h: f64,
    /// Every obstacle and other UAV past and clear, at the ownship's last
    /// step, and the ownship flying straight.
    own_clear: bool,
    /// Whether each other UAV (an intruder that avoids too; index 0 is the
    /// ownship's, unused) was flying straight at its last step.
    others_straight: Vec<bool>,
    all_clear: bool,
}

impl Watch {
    /// The watch of the ownship flying with `g`: its threat gate is the
    /// guidance's own ([`quatvo_guidance::threat_range_m`]).
    pub(crate) fn new(
        g: &quatvo_guidance::GuidanceConfig,
        volumes: quatvo_sim::FieldVolumes,
    ) -> Self {
        Self {
            safe_distance_m: g.safe_distance_m,
            protected_radius_m: g.protected_radius_m,
            lookahead_s: g.lookahead_time_s,
            protect: g.protect,
            volumes,
            avoiding: false,
            desired_q_nd: None,
            prev: Vec::new(),
            last_p: None,
            path_m: 0.0,
            start_z_m: None,
            excursion: Excursion::default(),
            min_h: f64::INFINITY,
            min_v: f64::INFINITY,
            v_at_min_h: f64::NAN,
            own_clear: false,
            others_straight: Vec::new(),
            all_clear: false,
        }
    }
}

impl Watch {
    /// Not avoiding, and flying within [`STRAIGHT_RAD`] of where the
    /// guidance points.
    fn straight(&self, v_n: DVec3) -> bool {
        let along = self
            .desired_q_nd
            .is_none_or(|q| v_n.angle_between(q * DVec3::X) <= STRAIGHT_RAD);
        !self.avoiding && along
    }
}

impl Watch {
    /// Another UAV's step: whether it flies straight (not avoiding, along
    /// where its guidance points).
    fn on_other(&mut self, v: &StepView<'_>) {
        if self.others_straight.len() <= v.uav {
            self.others_straight.resize(v.uav + 1, false);
        }
        let along = guided(v).is_none_or(|(avoiding, d)| {
            !avoiding && v.state.v_n().angle_between(d * DVec3::X) <= STRAIGHT_RAD
        });
        self.others_straight[v.uav] = along || v.last;
    }

    /// The ownship against one intruder `i` (an obstacle, or another
    /// UAV): the horizontal CPA, and whether it is past and clear.
    fn against(&mut self, v: &StepView<'_>, i: usize, (q, w_n): (DVec3, DVec3), r: f64) -> bool {
        let p = v.state.p_n;
        let r_n = q - p;
        let h = r_n.x.hypot(r_n.y);
        self.min_v = self.min_v.min(r_n.z.abs());
        if h < self.min_h {
            self.min_h = h;
            // Positive: the intruder above.
            self.v_at_min_h = -r_n.z;
        }
        let d = r_n.length();
        // Beyond the guidance's threat gate, and opening.
        let radius = quatvo_guidance::protected_radius_m(r, self.protect);
        let gate = quatvo_guidance::threat_range_m(
            self.safe_distance_m,
            radius,
            self.lookahead_s,
            (v.state.v_n() - w_n).length(),
        );
        let w = w_n - v.state.v_n();
        let clear = d > self.prev[i] && d > gate && self.volumes.clear_for_good(r_n, w);
        self.prev[i] = d;
        clear
    }
}

impl Observer for Watch {
    fn on_step(&mut self, v: &StepView<'_>) -> Result<(), SimError> {
        if v.uav != 0 {
            self.on_other(v);
            self.all_clear = self.own_clear && self.others_straight.iter().skip(1).all(|s| *s);
            return Ok(());
        }
        if let Some((avoiding, d)) = guided(v) {
            (self.avoiding, self.desired_q_nd) = (avoiding, Some(d));
        }
        let p = v.state.p_n;
        if let Some(q) = self.last_p {
            self.path_m += (p - q).length();
        }
        self.last_p = Some(p);
        let z0 = *self.start_z_m.get_or_insert(p.z);
        self.excursion.observe(v.state, v.wind_n, z0);
        let n_o = v.obstacles.len();
        self.prev
            .resize(n_o + v.uav_positions_n.len(), f64::INFINITY);
        let mut clear = true;
        for (i, s) in v.obstacle_states.iter().enumerate() {
            let sphere = s.protected_radius_m.unwrap_or(self.protected_radius_m);
            // A manoeuvring intruder is clear only once it flies straight.
            let straight = v.t_s >= v.obstacles[i].straight_from_s();
            clear &= self.against(v, i, (s.p_n, s.v_n), sphere) && straight;
        }
        let others = v.uav_positions_n.iter().zip(v.uav_velocities_n).enumerate();
        for (j, (q, w)) in others.skip(1) {
            if let Some(qw) = q.zip(*w) {
                clear &= self.against(v, n_o + j, qw, self.protected_radius_m);
            }
        }
        // An ownship that has arrived has left: nothing is left to meet.
        self.own_clear = (clear && self.straight(v.state.v_n())) || (v.last && v.arrived);
        self.all_clear = self.own_clear && self.others_straight.iter().skip(1).all(|s| *s);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether the watch calls the ownship clear after two plant steps of
    /// the campaign's base (d_safe 500 m, r_ps 100 m, T 25 s, flying north
    /// at 40 m/s) with an intruder `behind_m` behind it, flying south at
    /// 20 m/s: opening at 60 m/s.
    fn clear_after_two_steps(behind_m: f64) -> bool {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios/campaigns/base-head-on.toml");
        let base = Base::from_path(&path).unwrap();
        let mut raw = base.raw.clone();
        raw.obstacles = vec![ObstacleSection::constant(
            [-behind_m, 0.0, -100.0],
            [-20.0, 0.0, 0.0],
        )];
        let cfg = base.config(&raw).unwrap();
        let g = cfg.ownship().guidance();
        assert_eq!(
            (g.safe_distance_m, g.protected_radius_m, g.lookahead_time_s),
            (500.0, 100.0, 25.0)
        );
        let mut sim = Simulation::new(&cfg).unwrap();
        let mut watch = Watch::new(g, *cfg.volumes());
        for _ in 0..2 {
            sim.step(&mut [&mut watch]).unwrap();
        }
        watch.all_clear
    }

    #[test]
    fn the_early_end_waits_for_the_guidances_own_gate() {
        // By hand: the guidance protects the NMAC cylinder's bounding
        // sphere (the default `protect`), √(152.4² + 30.48²) = 155.42 m, so
        // its gate is max(500, 155.42 + 25·60) = 1,655.42 m. The watch's
        // old copy, max(500, 100, 25·60) = 1,500 m, called an intruder at
        // 1,550 m clear while the guidance still counted it; with the
        // sphere's radius alone it would have called 1,650 m clear.
        assert!(!clear_after_two_steps(1550.0));
        assert!(!clear_after_two_steps(1650.0));
        assert!(clear_after_two_steps(1660.0));
    }
}
