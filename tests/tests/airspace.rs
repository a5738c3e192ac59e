//! Airspaces (`quatvo_sim::Airspace`): the broad phase against a brute-force
//! all-pairs run, bit for bit; the result whatever the thread count; and
//! the counts against their definitions (every loss of separation is a pair
//! inside the NMAC cylinder, found by brute force over the flights' tracks).

use crate::common::scenario_path;
use quatvo_io::LoadScenario as _;
use quatvo_sim::{
    Airspace, AirspaceObserver, BroadPhase, FlightRow, FlowSpec, LosRow, Region, SectorSpec,
    SimConfig, SimError, TrafficSpec,
};

#[derive(Default, Debug, PartialEq)]
struct Rows {
    flights: Vec<FlightRow>,
    los: Vec<LosRow>,
}

impl AirspaceObserver for Rows {
    fn on_flight(&mut self, row: &FlightRow) -> Result<(), SimError> {
        self.flights.push(*row);
        Ok(())
    }
    fn on_los(&mut self, row: &LosRow) -> Result<(), SimError> {
        self.los.push(*row);
        Ok(())
    }
}

/// A 4 km square at one level, two crossing flows: dense enough that the
/// flights meet (about 25 aloft), small enough to brute-force.
fn traffic(rate_per_hour: f64, duration_s: f64) -> TrafficSpec {
    TrafficSpec {
        seed: 11,
        duration_s,
        min_route_m: 1000.0,
        spawn_clearance: quatvo_sim::SpawnClearance::default(),
        sector: SectorSpec {
            north_m: [0.0, 4000.0],
            east_m: [0.0, 4000.0],
            altitude_band_m: None,
            layers_m: vec![100.0],
        },
        spawns: Vec::new(),
        flows: vec![
            FlowSpec {
                name: "any".into(),
                rate_per_hour,
                origin: Region::Edge,
                destination: Region::Edge,
                speed_m_s: [38.0, 42.0],
            },
            FlowSpec {
                name: "to-centre".into(),
                rate_per_hour: rate_per_hour / 4.0,
                origin: Region::Edge,
                destination: Region::Box {
                    north_m: [1500.0, 2500.0],
                    east_m: [1500.0, 2500.0],
                },
                speed_m_s: [38.0, 42.0],
            },
        ],
    }
}

fn fly(config: &SimConfig, t: &TrafficSpec, bp: BroadPhase) -> (Rows, quatvo_sim::AirspaceCounts) {
    let mut a = Airspace::new(config, t).unwrap().with_broad_phase(bp);
    let mut rows = Rows::default();
    a.run(&mut rows, 1000, &mut |_| true).unwrap();
    (rows, a.counts().clone())
}

fn base() -> SimConfig {
    SimConfig::from_path(&scenario_path("airspace/base.toml")).unwrap()
}

/// Oracle: every pair, every step (`BroadPhase::AllPairs`). The grid must
/// give the same rows and counts bit for bit, with and without avoidance.
#[test]
fn grid_equals_brute_force_all_pairs_bit_for_bit() {
    let t = traffic(600.0, 240.0);
    for config in [base(), base().without_avoidance().unwrap()] {
        let (grid, gc) = fly(&config, &t, BroadPhase::Grid);
        let (all, ac) = fly(&config, &t, BroadPhase::AllPairs);
        assert!(grid.flights.len() > 20, "{}", grid.flights.len());
        assert_eq!(grid, all);
        assert_eq!(gc, ac);
    }
}

/// One thread or two: the same rows and counts, bit for bit.
#[test]
fn one_thread_or_two_give_the_same_bits() {
    let t = traffic(600.0, 180.0);
    let config = base();
    let on = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| fly(&config, &t, BroadPhase::Grid))
    };
    assert_eq!(on(1), on(2));
}

/// Oracle: a brute-force scan of every pair of every snapshot, with the
/// NMAC test written out (|Δh| < 152.4 m and |Δz| < 30.48 m). Its events
/// (a pair inside from one step to the first step outside) must be the
/// run's loss rows, one for one, with the same minimum distance and the
/// pair's midpoint at its first step of that distance.
#[test]
fn every_loss_row_is_a_pair_a_brute_force_scan_finds_inside_the_cylinder() {
    #[derive(Default)]
    struct Scan {
        rows: Rows,
        open: std::collections::BTreeMap<(u64, u64), (f64, f64, [f64; 3])>,
        events: Vec<(u64, u64, f64, f64, f64, [f64; 3])>,
        last_ids: Vec<u64>,
    }
    impl AirspaceObserver for Scan {
        fn on_flight(&mut self, row: &FlightRow) -> Result<(), SimError> {
            self.rows.on_flight(row)
        }
        fn on_los(&mut self, row: &LosRow) -> Result<(), SimError> {
            self.rows.on_los(row)
        }
        fn on_snapshot(&mut self, t: f64, ids: &[u64], p: &[glam::DVec3]) {
            let mut inside = std::collections::BTreeMap::new();
            for i in 0..p.len() {
                for j in i + 1..p.len() {
                    let s = p[j] - p[i];
                    if s.truncate().length() < 152.4 && s.z.abs() < 30.48 {
                        let mid = (p[i] + p[j]) / 2.0;
                        inside.insert((ids[i], ids[j]), (s.length(), [mid.x, mid.y, mid.z]));
                    }
                }
            }
            let ended: Vec<_> = self
                .open
                .keys()
                .filter(|k| !inside.contains_key(k))
                .copied()
                .collect();
            for k in ended {
                let (start, min, at) = self.open.remove(&k).unwrap();
                self.events.push((k.0, k.1, start, t, min, at));
            }
            for (k, (d, mid)) in inside {
                let e = self.open.entry(k).or_insert((t, d, mid));
                if d < e.1 {
                    (e.1, e.2) = (d, mid);
                }
            }
            self.last_ids = ids.to_vec();
        }
    }
    let config = base().without_avoidance().unwrap();
    let mut a = Airspace::new(&config, &traffic(600.0, 240.0)).unwrap();
    let mut scan = Scan::default();
    a.run(&mut scan, 1000, &mut |_| true).unwrap();
    let mut rows: Vec<_> = scan
        .rows
        .los
        .iter()
        .map(|r| {
            (
                r.flight_a,
                r.flight_b,
                r.start_s,
                r.min_separation_m,
                r.at_n.to_array(),
            )
        })
        .collect();
    rows.sort_by(|a, b| a.partial_cmp(b).unwrap());
    // Pairs still inside when a flight or the run ended close there too:
    // the scan's open events are closed at their last step's time + dt.
    let mut events: Vec<_> = scan
        .events
        .iter()
        .map(|e| (e.0, e.1, e.2, e.4, e.5))
        .collect();
    events.extend(scan.open.iter().map(|(k, v)| (k.0, k.1, v.0, v.1, v.2)));
    events.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert!(rows.len() >= 10, "{}", rows.len());
    assert_eq!(rows.len(), events.len());
    for (r, e) in rows.iter().zip(&events) {
        assert_eq!((r.0, r.1, r.2, r.3), (e.0, e.1, e.2, e.3));
        // The midpoint: p + s/2 in the run, (p_i + p_j)/2 here.
        let (run, at) = (glam::DVec3::from_array(r.4), glam::DVec3::from_array(e.4));
        assert!((run - at).length() < 1e-9, "{run:?} vs {at:?}");
    }
}

/// The top view's tracks (`quatvo_campaign::airspace_tracks`) against a
/// brute-force record of every snapshot at a multiple of 10 s (counted in
/// plant steps): one track per flight seen at such an instant, holding its
/// (north, east) at each, and one loss marker per loss row, at its
/// midpoint.
#[test]
fn the_top_views_tracks_are_the_snapshots_every_ten_seconds() {
    use quatvo_campaign::airspace_tracks::{TRACK_EVERY_S, Tracks};
    #[derive(Default)]
    struct Both {
        tracks: Tracks,
        rows: Rows,
        every: std::collections::BTreeMap<u64, Vec<[f32; 2]>>,
        step: u64,
    }
    impl AirspaceObserver for Both {
        fn on_flight(&mut self, row: &FlightRow) -> Result<(), SimError> {
            self.tracks.on_flight(row)?;
            self.rows.on_flight(row)
        }
        fn on_los(&mut self, row: &LosRow) -> Result<(), SimError> {
            self.tracks.on_los(row)?;
            self.rows.on_los(row)
        }
        fn on_snapshot(&mut self, t: f64, ids: &[u64], p: &[glam::DVec3]) {
            self.tracks.on_snapshot(t, ids, p);
            // 10 s is 1,000 plant steps of 10 ms.
            if self.step.is_multiple_of(1000) {
                for (id, p) in ids.iter().zip(p) {
                    self.every
                        .entry(*id)
                        .or_default()
                        .push([p.x as f32, p.y as f32]);
                }
            }
            self.step += 1;
        }
    }
    let config = base().without_avoidance().unwrap();
    assert_eq!(config.time().spec.plant_step_s, 0.01);
    assert_eq!(TRACK_EVERY_S, 10.0);
    let mut a = Airspace::new(&config, &traffic(600.0, 240.0)).unwrap();
    let mut b = Both::default();
    a.run(&mut b, 1000, &mut |_| true).unwrap();
    let mut got: Vec<Vec<[f32; 2]>> = b.tracks.all().map(|t| t.points.clone()).collect();
    let mut want: Vec<Vec<[f32; 2]>> = b.every.into_values().collect();
    let key = |v: &Vec<[f32; 2]>| {
        v.iter()
            .map(|p| [p[0].to_bits(), p[1].to_bits()])
            .collect::<Vec<_>>()
    };
    got.sort_by_key(key);
    want.sort_by_key(key);
    assert!(want.len() >= 20, "{}", want.len());
    assert_eq!(got, want);
    let at: Vec<[f32; 2]> = b
        .rows
        .los
        .iter()
        .map(|r| [r.at_n.x as f32, r.at_n.y as f32])
        .collect();
    assert!(!at.is_empty());
    assert_eq!(b.tracks.losses, at);
}

/// The shipped base resolves by heading alone in wings-level planes
/// (D48): in a dense small airspace every flight stays within the NMAC
/// cylinder's half-height (30.48 m) of its level, so no loss is avoided by
/// leaving the level; with the paper's body planes and inclined set (the
/// base as it was), flights strayed by hundreds of metres.
#[test]
fn heading_only_flights_keep_their_level() {
    let shipped = base();
    let g = shipped.uavs()[0].guidance();
    assert_eq!(g.plane_frame, quatvo_guidance::PlaneFrame::Level);
    let (rows, counts) = fly(&shipped, &traffic(600.0, 240.0), BroadPhase::Grid);
    assert!(counts.conflicts > 0 && rows.flights.len() >= 20);
    for f in &rows.flights {
        let level = -f.request.origin_n.z;
        let [low, high] = f.altitude_range_m;
        assert!(
            level - low < 30.48 && high - level < 30.48,
            "flight {}: {low}..{high} m at level {level} m",
            f.id
        );
    }
    // The paper's planes in the body frame, for contrast: some flight
    // leaves its level by more than the half-height.
    let mut raw = crate::common::load_raw("airspace/base.toml");
    raw.avoidance.plane_mode = quatvo_io::scenario::PlaneMode::Updated;
    raw.avoidance.planes_deg = vec![0.0, 45.0, -45.0, 90.0];
    raw.avoidance.plane_frame = quatvo_io::scenario::PlaneFrameKey::Body;
    let paper = SimConfig::from_file(&raw, "paper-planes", None).unwrap();
    let (rows, _) = fly(&paper, &traffic(600.0, 240.0), BroadPhase::Grid);
    let strayed = rows.flights.iter().filter(|f| {
        let level = -f.request.origin_n.z;
        level - f.altitude_range_m[0] > 30.48 || f.altitude_range_m[1] - level > 30.48
    });
    assert!(strayed.count() > 0);
}

/// An airspace file with `edit` applied to the small sweep's text, read
/// from a folder that also holds the base.
fn load_edited(edit: impl Fn(String) -> String) -> Result<(), String> {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(scenario_path("airspace/small-sweep.toml")).unwrap();
    std::fs::copy(
        scenario_path("airspace/base.toml"),
        dir.path().join("base.toml"),
    )
    .unwrap();
    let p = dir.path().join("a.toml");
    std::fs::write(&p, edit(text)).unwrap();
    quatvo_campaign::AirspaceRun::from_path(&p)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// Each bad value is refused by `from_path` (what `quatvo airspace` reads
/// first), with its key named.
#[test]
fn bad_airspace_values_name_their_key() {
    assert!(load_edited(|t| t).is_ok());
    for (from, to, key) in [
        (
            "rate_per_hour = 500.0",
            "rate_per_hour = nan",
            "traffic.flows[0].rate_per_hour",
        ),
        (
            "speed_m_s = [38.0, 42.0]",
            "speed_m_s = [42.0, 38.0]",
            "traffic.flows[0].speed_m_s",
        ),
        // The paper's UAV cannot turn at 1 m/s (its kinodynamic response).
        (
            "speed_m_s = [38.0, 42.0]",
            "speed_m_s = [1.0, 42.0]",
            "traffic.flows[0].speed_m_s",
        ),
        (
            "duration_s = 600.0",
            "duration_s = -1.0",
            "traffic.duration_s",
        ),
        (
            "layers_m = [100.0]",
            "layers_m = [100.0]\naltitude_band_m = [1.0, 2.0]",
            "traffic.sector.layers_m",
        ),
        (
            "north_m = [0.0, 6000.0]",
            "north_m = [0.0, 1e9]",
            "traffic.sector.north_m",
        ),
        ("\"orca\"]", "\"orca\", \"paper\"]", "arms[4]"),
        ("arms = [\"none\", ", "arms = [", "arms"),
        (
            "[100.0, 200.0, 400.0, 800.0]",
            "[100.0, 0.0]",
            "sweep.rate_per_hour[1]",
        ),
        (
            "duration_s = 600.0",
            "duration_s = 600.0\nmin_route_m = 1e7",
            "traffic.min_route_m",
        ),
    ] {
        assert!(load_edited(|t| t.clone()).is_ok());
        let e = load_edited(|t| {
            assert!(t.contains(from), "{from}");
            t.replacen(from, to, 1)
        })
        .unwrap_err();
        assert!(e.contains(&format!("`{key}`")), "{key}: {e}");
    }
    let e = load_edited(|t| t.replace("[traffic]", "bogus = 1\n[traffic]")).unwrap_err();
    assert!(e.contains("bogus"), "{e}");
    // Parse errors: the parser names the line; the message says what a
    // value must be.
    for (from, to, says) in [
        (
            "north_m = [0.0, 6000.0]",
            "north_m = [0.0, 6000.0, 1.0]",
            "exactly 2 numbers",
        ),
        (
            "speed_m_s = [38.0, 42.0]",
            "speed_m_s = [38.0]",
            "exactly 2 numbers",
        ),
        (
            "speed_m_s = [38.0, 42.0]",
            "speed_m_s = [38.0, 42.0]\norigin = \"middle\"",
            "a region is",
        ),
        (
            "speed_m_s = [38.0, 42.0]",
            "speed_m_s = [38.0, 42.0]\norigin = { north_m = [0.0, 1.0] }",
            "both keys",
        ),
    ] {
        let e = load_edited(|t| t.replacen(from, to, 1)).unwrap_err();
        assert!(e.contains(says), "{to}: {e}");
    }
}

/// Every shipped airspace file loads as `quatvo airspace` reads it, and
/// every other file of `scenarios/airspace/` (the base, the swaps) as a
/// scenario `quatvo run` can fly.
#[test]
fn every_shipped_airspace_file_loads() {
    let mut airspaces = 0;
    for dir in ["airspace", "airspace/swaps"] {
        for e in std::fs::read_dir(scenario_path(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_none_or(|x| x != "toml") {
                continue;
            }
            let text = std::fs::read_to_string(&p).unwrap();
            if text.contains("[traffic]") {
                quatvo_campaign::AirspaceRun::from_path(&p)
                    .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                airspaces += 1;
            } else {
                SimConfig::from_path(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            }
        }
    }
    assert!(airspaces >= 5, "{airspaces}");
}
