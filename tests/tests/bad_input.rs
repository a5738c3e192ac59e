//! Bad input found by trying about 1,200 of them as a new user would
//! (issue 20, §4): each class is refused at load with the key and the
//! problem, never a panic, a runaway read, a silent truncation or an echo
//! of another file. The oracle of each case is the rule it breaks, stated
//! in the test (a fixed-length array's length, the scenario's folder, the
//! duration, DAIDALUS's file layout).

use quatvo_io::LoadScenario as _;
use quatvo_sim::SimConfig;
use std::path::{Path, PathBuf};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/examples")
}

/// The head-on example with `from` replaced by `to` (appended when `from`
/// is empty), loaded from the examples folder: the error a user sees.
fn error_of(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(examples().join("head-on.toml")).unwrap();
    let text = if from.is_empty() {
        format!("{text}\n{to}\n")
    } else {
        assert!(text.contains(from), "{from}");
        text.replacen(from, to, 1)
    };
    let dir = examples();
    match SimConfig::from_toml_str(&text, "bad.toml", Some(&dir)) {
        Ok(_) => panic!("accepted: {to}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_bank_limit_outside_0_to_90_deg_is_named_not_a_panic() {
    // Before: NaN, ±inf and 1e308 reached f64::clamp with min > max and
    // panicked in BankToTurn::turn (exit 101).
    for bad in ["nan", "inf", "-inf", "1e308", "-1.0", "0.0", "90.0"] {
        let e = error_of("", &format!("[guidance]\nmax_bank_deg = {bad}"));
        assert!(e.contains("guidance.max_bank_deg"), "{bad}: {e}");
    }
}

#[test]
fn a_bank_limit_beyond_the_load_factor_gives_the_allowed_range() {
    // The paper UAV's limit n_max: a level turn at φ needs n = 1/cos φ, so
    // the largest bank is acos(1/n_max); 89° needs n = 57.3.
    let e = error_of("", "[guidance]\nmax_bank_deg = 89.0");
    assert!(e.contains("guidance.max_bank_deg"), "{e}");
    assert!(e.contains("must be in (0, "), "{e}");
    assert!(e.contains("57.30"), "{e}");
}

#[test]
fn fixed_length_arrays_refuse_extra_elements() {
    // Before: serde's [f64; N] read N elements and TOML dropped the rest,
    // so `validate` said ok.
    let cases = [
        (
            "position_n_m = [0.0, 0.0, -100.0]",
            "position_n_m = [0.0, 0.0, -100.0, 1.0]",
            "exactly 3",
        ),
        (
            "ks = [2.0, 2.0, 2.0]",
            "ks = [2.0, 2.0, 2.0, -5.0, nan]",
            "exactly 3",
        ),
        (
            "attitude = [1.0, 0.0, 0.0, 0.0]",
            "attitude = [1.0, 0.0, 0.0, 0.0, 0.0]",
            "exactly 4",
        ),
        (
            "velocity_n_m_s = [-20.0, 0.0, 0.0]",
            "velocity_n_m_s = [-20.0, 0.0, 0.0, 7.0]",
            "exactly 3",
        ),
        (
            "position_n_m = [0.0, 0.0, -100.0]",
            "position_n_m = [0.0, 0.0]",
            "exactly 3",
        ),
    ];
    for (from, to, want) in cases {
        let e = error_of(from, to);
        assert!(e.contains(want) && e.contains("bad.toml"), "{to}: {e}");
    }
    let e = error_of("", "[wind]\nsteady_n_m_s = [1.0, 2.0, 3.0, 4.0]");
    assert!(e.contains("exactly 3"), "{e}");
    let e = error_of(
        "position_n_m = [1800.0, 0.0, -100.0]\nvelocity_n_m_s = [-20.0, 0.0, 0.0]",
        "waypoints_s_m = [[0.0, 1800.0, 0.0, -100.0, 5.0], [10.0, 1600.0, 0.0, -100.0]]",
    );
    assert!(e.contains("row 0") && e.contains("exactly 4"), "{e}");
}

#[test]
fn a_sensing_latency_as_long_as_the_run_is_refused() {
    // Flown for 20 s, a 30 s latency delivers nothing (within the 60 s
    // bound every latency must keep).
    let text = std::fs::read_to_string(examples().join("head-on.toml"))
        .unwrap()
        .replacen("duration_s = 150.0", "duration_s = 20.0", 1)
        + "\n[sensing]\nlatency_s = 30.0\n";
    let e = SimConfig::from_toml_str(&text, "bad.toml", Some(&examples()))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`sensing.latency_s`") && e.contains("`time.duration_s` (20 s)"),
        "{e}"
    );
}

/// Each sensing value is named by its own key. Before, a name the table
/// did not list fell through to `sensing.filter_accel_sigma_m_s2`: a
/// 20-sigma buffer was reported as a bad filter acceleration.
#[test]
fn every_bad_sensing_value_names_its_own_key() {
    let head_on = std::fs::read_to_string(examples().join("head-on.toml")).unwrap();
    for (line, key) in [
        ("buffer_sigmas = 20.0", "`sensing.buffer_sigmas`"),
        ("position_sigma_m = -1.0", "`sensing.position_sigma_m`"),
        ("velocity_sigma_m_s = 1e9", "`sensing.velocity_sigma_m_s`"),
        ("range_m = 0.0", "`sensing.range_m`"),
        ("period_s = -0.5", "`sensing.period_s`"),
        (
            "filter_accel_sigma_m_s2 = 0.0",
            "`sensing.filter_accel_sigma_m_s2`",
        ),
    ] {
        let text = format!("{head_on}\n[sensing]\n{line}\n");
        let e = SimConfig::from_toml_str(&text, "bad.toml", Some(&examples()))
            .unwrap_err()
            .to_string();
        assert!(e.contains(key), "{line}: {e}");
    }
}

#[test]
fn validate_refuses_a_name_run_could_not_write() {
    // Before: a 300-character UAV name passed validation, and the run
    // failed with "File name too long" on a hidden temporary path.
    let uav = format!(
        "[[uavs]]\nname = \"{}\"\n[uavs.aircraft]\nmodel = \"paper-uav\"\nposition_n_m = [0.0, 100.0, -100.0]\nvelocity_b_m_s = [40.0, 0.0, 0.0]\nattitude = [1.0, 0.0, 0.0, 0.0]\nrates_b_rad_s = [0.0, 0.0, 0.0]\n[uavs.goal]\nposition_n_m = [3000.0, 100.0, -100.0]\narrival_radius_m = 5.0\nspeed_m_s = 40.0",
        "u".repeat(300)
    );
    let e = error_of("", &uav);
    assert!(e.contains("uavs[0].name") && e.contains("64 bytes"), "{e}");
}

fn obstacle_track(track: &str) -> String {
    error_of(
        "position_n_m = [1800.0, 0.0, -100.0]\nvelocity_n_m_s = [-20.0, 0.0, 0.0]",
        &format!("track = \"{track}\""),
    )
}

#[test]
fn paths_stay_in_the_scenario_folder_and_no_file_is_quoted() {
    // Before: `track = "../../../../../etc/passwd"` printed that file's
    // first line in the header error.
    let e = obstacle_track("../../../../../../../../etc/passwd");
    assert!(
        e.contains("obstacles[0].track") && e.contains("is outside"),
        "{e}"
    );
    assert!(!e.contains("root:"), "{e}");
    let e = error_of(
        "model = \"paper-uav\"",
        "model = \"../aircraft/aerosonde.toml\"",
    );
    assert!(
        e.contains("aircraft.model") && e.contains("is outside"),
        "{e}"
    );
    // Allowed explicitly, the same file loads.
    assert!(with_model_outside("../aircraft/aerosonde.toml").is_ok());
}

/// The head-on example with `aircraft.model = model`, loaded from the
/// examples folder with `--allow-outside`.
fn with_model_outside(model: &str) -> Result<SimConfig, quatvo_sim::SimError> {
    let text = std::fs::read_to_string(examples().join("head-on.toml"))
        .unwrap()
        .replacen("model = \"paper-uav\"", &format!("model = \"{model}\""), 1);
    let raw = quatvo_io::ScenarioFile::from_toml_str(&text, "x.toml").unwrap();
    let dir = examples();
    let at = quatvo_io::scenario::InputDir {
        dir: Some(&dir),
        allow_outside: true,
        frozen: None,
    };
    SimConfig::from_file_in(&raw, "x.toml", at)
}

#[test]
fn an_empty_path_says_so() {
    // Before: "Is a directory" (the empty path joined to the folder).
    let e = obstacle_track("");
    assert!(
        e.contains("obstacles[0].track") && e.contains("empty"),
        "{e}"
    );
}

#[test]
fn endless_and_special_files_are_refused_before_they_are_read() {
    // Before: model = "/dev/zero" grew to 24 GB until the kernel killed
    // the process. /dev/zero is a character device: not a regular file.
    if !Path::new("/dev/zero").exists() {
        return;
    }
    let e = with_model_outside("/dev/zero").unwrap_err().to_string();
    assert!(e.contains("not a regular file"), "{e}");
    let e = SimConfig::from_path(Path::new("/dev/zero"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("not a regular file"), "{e}");
    let e = quatvo_campaign::Campaign::from_path(Path::new("/dev/zero"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("not a regular file"), "{e}");
}

const DAA: &str = "NAME sx sy sz vx vy vz time\n\
[none] [m] [m] [m] [m/s] [m/s] [m/s] [s]\n\
own 0 0 100 0 40 0 0\n\
intr 0 2000 100 0 -20 0 0\n\
own 0 40 100 0 40 0 1\n\
intr 0 1980 100 0 -20 0 1\n";

#[test]
fn daa_rows_out_of_time_order_or_repeated_are_refused() {
    // DAIDALUS's file walker reads the rows as a time series: all aircraft
    // at one time, then the next. Before: such rows were silently sorted
    // and a repeat replaced the first.
    use quatvo_io::daa::read_daa;
    assert_eq!(read_daa(DAA).unwrap().states.len(), 4);
    let swapped = DAA.replace("own 0 40 100 0 40 0 1\n", "") + "own 0 40 100 0 40 0 0.5\n";
    let e = read_daa(&swapped).unwrap_err().to_string();
    assert!(e.contains("line 6") && e.contains("earlier"), "{e}");
    let repeated = format!("{DAA}intr 0 1980 100 0 -20 0 1\n");
    let e = read_daa(&repeated).unwrap_err().to_string();
    assert!(
        e.contains("line 7") && e.contains("repeats") && e.contains("line 6"),
        "{e}"
    );
}

#[test]
fn daa_units_rows_and_longitudes_are_checked_and_a_bom_is_read() {
    use quatvo_io::daa::read_daa;
    let short = DAA.replace("[none] [m] [m] [m] [m/s] [m/s] [m/s] [s]", "[none] [m] [m]");
    let e = read_daa(&short).unwrap_err().to_string();
    assert!(
        e.contains("lists 3 units") && e.contains("8 columns"),
        "{e}"
    );
    let geo = "NAME lat lon alt trk gs vs time\n\
[none] [deg] [deg] [m] [deg] [m/s] [m/s] [s]\n\
own 37.1 190.0 100 0 40 0 0\n";
    let e = read_daa(geo).unwrap_err().to_string();
    assert!(e.contains("longitude beyond ±180°"), "{e}");
    // Before: a byte-order mark made the header's first column `\u{feff}name`.
    let bom = format!("\u{feff}{DAA}");
    assert_eq!(read_daa(&bom).unwrap(), read_daa(DAA).unwrap());
}

/// The chain of `e`'s sources, outermost first.
fn chain<'a>(
    e: &'a (dyn std::error::Error + 'static),
) -> Vec<&'a (dyn std::error::Error + 'static)> {
    let mut out = vec![e];
    while let Some(s) = out.last().unwrap().source() {
        out.push(s);
    }
    out
}

#[test]
fn errors_carry_their_sources_down_to_the_operating_system() {
    // Before: the campaign error copied the sim error's text, and both
    // held the operating system's message as a String. The oracle: the
    // kernel's own answer for a path that does not exist (ENOENT) and for
    // a file used as a folder (ENOTDIR).
    let missing = Path::new("/nonexistent-quatvo-folder");
    let e = quatvo_campaign::shard::Shard::read(missing).unwrap_err();
    let c = chain(&e);
    let io = c.last().unwrap().downcast_ref::<std::io::Error>().unwrap();
    assert_eq!(io.kind(), std::io::ErrorKind::NotFound, "{e}");
    assert!(c.len() >= 3, "campaign error → input error → io error: {e}");
    if Path::new("/dev/null").exists() {
        let e = quatvo_io::output::write_atomic(Path::new("/dev/null/x.csv"), b"x").unwrap_err();
        let last = chain(&e)
            .last()
            .unwrap()
            .downcast_ref::<std::io::Error>()
            .map(|i| i.kind());
        assert!(last.is_some(), "{e}");
    }
}

#[test]
fn schema_errors_name_the_key_path_that_serde_reports() {
    // The oracle is the key this test breaks. Before: a Parse error with
    // the parser's message only, so Python's ScenarioError.key was None.
    let text = std::fs::read_to_string(examples().join("head-on.toml")).unwrap();
    for (from, to, key) in [
        ("speed_m_s = 40.0", "speed_m_s = \"fast\"", "goal.speed_m_s"),
        (
            "guidance_period_s = 0.5",
            "guidance_period_s = 0.5\nduraton = 5.0",
            "time.duraton",
        ),
        (
            "ks = [2.0, 2.0, 2.0]",
            "ks = [2.0, 2.0, 2.0, 2.0]",
            "control.ks",
        ),
    ] {
        let e = quatvo_io::ScenarioFile::from_toml_str(&text.replacen(from, to, 1), "bad.toml")
            .unwrap_err();
        match e {
            quatvo_sim::SimError::Invalid {
                key: k, problem, ..
            } => {
                assert_eq!(k, key, "{problem}");
                assert!(problem.contains("line "), "{problem}");
            }
            other => panic!("{key}: {other}"),
        }
    }
}
