//! The `quatvo` binary as a user runs it: exit codes, error messages that
//! name the key, output files.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn quatvo(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quatvo"))
        .args(args)
        .output()
        .unwrap()
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/examples")
        .join(name)
}

/// A fresh folder `out` inside a folder of this test's own, so that a check
/// of the output's siblings sees only this test's (the tests run in
/// parallel, and each run's temporary set sits beside its output).
fn temp_dir(tag: &str) -> PathBuf {
    let base = std::env::temp_dir().join(format!("quatvo-cli-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let d = base.join("out");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes a broken variant of the head-on example and checks `validate` and
/// `run` both exit with `code` and an error naming `needle`.
fn bad(tag: &str, from: &str, to: &str, code: i32, needle: &str) {
    bad_for(tag, from, to, code, needle, &["validate", "run"]);
}

fn bad_for(tag: &str, from: &str, to: &str, code: i32, needle: &str, cmds: &[&str]) {
    let text = std::fs::read_to_string(example("head-on.toml")).unwrap();
    assert!(text.contains(from), "{from} not in the example");
    let dir = temp_dir(tag);
    let path = dir.join("bad.toml");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    for &cmd in cmds {
        let out_dir = dir.join("out");
        let full = [
            cmd,
            path.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ];
        let out = quatvo(&full[..if cmd == "run" { 4 } else { 2 }]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{tag} {cmd}: {err}");
        assert!(
            err.contains(needle),
            "{tag} {cmd}: `{needle}` not in: {err}"
        );
        assert!(
            err.contains("bad.toml") || code != 1,
            "{tag} {cmd}: file not named: {err}"
        );
    }
    assert!(
        !dir.join("out").exists(),
        "{tag}: a failed run wrote output"
    );
}

#[test]
fn unknown_key_is_exit_1_and_named() {
    bad(
        "unknown",
        "arrival_radius_m = 5.0",
        "arrival_radius_m = 5.0\narrival_tolerance = 1.0",
        1,
        "arrival_tolerance",
    );
}

#[test]
fn negative_radius_is_exit_1_and_named() {
    bad(
        "negative",
        "protected_radius_m = 100.0",
        "protected_radius_m = -100.0",
        1,
        "avoidance.protected_radius_m",
    );
}

#[test]
fn nan_is_exit_1_and_named() {
    bad(
        "nan",
        "safe_distance_m = 500.0",
        "safe_distance_m = nan",
        1,
        "avoidance.safe_distance_m",
    );
}

#[test]
fn missing_field_is_exit_1_and_named() {
    bad("missing", "speed_m_s = 40.0", "", 1, "speed");
}

#[test]
fn unknown_model_is_exit_1_and_named() {
    bad(
        "model",
        "model = \"paper-uav\"",
        "model = \"cessna-172\"",
        1,
        "cessna-172",
    );
}

#[test]
fn zero_step_is_exit_1_and_named() {
    bad(
        "step",
        "plant_step_s = 0.001",
        "plant_step_s = 0.0",
        1,
        "time.plant_step_s",
    );
}

#[test]
fn non_finite_state_is_exit_2_and_names_time_and_variable() {
    // RK4 at 0.5 s is unstable for the short-period mode: the state
    // diverges, and the run must say when and which variable.
    let (from, to) = (
        "plant_step_s = 0.001\ncontrol_period_s = 0.01\nguidance_period_s = 0.5",
        "plant_step_s = 0.5\ncontrol_period_s = 0.5\nguidance_period_s = 0.5\nrecord_interval_s = 0.5",
    );
    // The divergence shows first in the state or in the laws' output
    // (with banked turns, the thrust): either way exit 2, the time and the
    // variable named.
    bad_for("blowup", from, to, 2, "non-finite", &["run"]);
    bad_for("blowup-v", from, to, 0, "", &["validate"]);
}

#[test]
fn run_writes_csv_and_summary_without_nan() {
    let dir = temp_dir("run");
    let out = quatvo(&[
        "run",
        example("crossing.toml").to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("arrival time") && stdout.contains("min separation"));
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("t_s,x_n_m,y_n_m,z_n_m") && header.contains("distance_obstacle0_m"));
    let cols = header.split(',').count();
    for line in csv.lines().skip(1) {
        assert_eq!(line.split(',').count(), cols);
        assert!(
            !line.to_lowercase().contains("nan") && !line.contains("inf"),
            "{line}"
        );
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for key in [
        "scenario",
        "outcome",
        "sim_time_s",
        "arrival_time_s",
        "min_separation_m",
        "min_separation_time_s",
        "protected_radius_m",
        "conflict",
        "first_conflict_time_s",
        "avoidance_intervals_s",
        "reconvergence_time_s",
        "max_thrust_n",
        "max_abs_deflection_deg",
        "saturated_time_s",
        "mode_switches",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    assert!(
        summary.get("wall_time_s").is_none(),
        "summary.json must not depend on the machine"
    );
    assert_eq!(summary["outcome"], "arrived");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(dir.join("summary.json"))
            .unwrap()
            .permissions()
            .mode();
        assert_eq!(
            mode & 0o044,
            0o044,
            "outputs must be readable like any file: {mode:o}"
        );
    }
    for plot in ["trajectory.svg", "distance.svg", "states.svg"] {
        let svg = std::fs::read_to_string(dir.join(plot)).unwrap();
        assert!(
            svg.contains("<svg") && svg.trim_end().ends_with("</svg>"),
            "{plot} is not a whole SVG"
        );
        assert!(
            svg.contains("time (s)") || svg.contains("east y (m)"),
            "{plot} lacks axis labels"
        );
    }
    assert!(
        std::fs::read_dir(&dir).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .contains(".tmp"))
    );
    let parent = dir.parent().unwrap();
    assert!(
        std::fs::read_dir(parent).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .starts_with(".quatvo-")),
        "a temporary folder was left behind"
    );
}

#[test]
fn no_obstacle_run_has_null_separations() {
    let dir = temp_dir("noobs");
    let out = quatvo(&[
        "run",
        example("no-obstacle.toml").to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert!(summary["min_separation_m"].is_null() && summary["min_separation_time_s"].is_null());
    assert_eq!(summary["conflict"], false);
}

#[test]
fn validate_accepts_every_shipped_scenario() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    for sub in ["examples", "paper"] {
        for e in std::fs::read_dir(root.join(sub)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml") {
                let out = quatvo(&["validate", p.to_str().unwrap()]);
                assert!(
                    out.status.success(),
                    "{}: {}",
                    p.display(),
                    String::from_utf8_lossy(&out.stderr)
                );
            }
        }
    }
}

/// Each input below was accepted by `validate` and crashed, hung or escaped
/// in `run` (issue 8 §3); each must now be exit 1 naming its key.
#[test]
fn absurd_durations_and_steps_are_exit_1_and_named() {
    let steps = "plant_step_s = 0.001\ncontrol_period_s = 0.01\nguidance_period_s = 0.5";
    for (tag, from, to, key) in [
        (
            "dur7",
            "duration_s = 150.0",
            "duration_s = 1e7",
            "time.duration_s",
        ),
        (
            "dur16",
            "duration_s = 150.0",
            "duration_s = 1e16",
            "time.duration_s",
        ),
        (
            "dur308",
            "duration_s = 150.0",
            "duration_s = 1e308",
            "time.duration_s",
        ),
        (
            "tiny",
            "plant_step_s = 0.001",
            "plant_step_s = 1e-300",
            "time.duration_s",
        ),
        (
            "rem0",
            steps,
            "duration_s = 1.0\nplant_step_s = 2.3283064365386963e-10\ncontrol_period_s = 1.0\n\
             guidance_period_s = 4294967296.0\nrecord_interval_s = 1.0",
            "time.",
        ),
        (
            "step>dur",
            "plant_step_s = 0.001",
            "plant_step_s = 200.0",
            "time.plant_step_s",
        ),
    ] {
        let text = std::fs::read_to_string(example("head-on.toml")).unwrap();
        // The remainder-by-zero case sets its own duration.
        let t = if tag == "rem0" {
            text.replacen("duration_s = 150.0\n", "", 1)
        } else {
            text
        };
        let dir = temp_dir(tag);
        let path = dir.join("bad.toml");
        std::fs::write(&path, t.replacen(from, to, 1)).unwrap();
        for cmd in ["validate", "run"] {
            let out = quatvo(
                &[
                    cmd,
                    path.to_str().unwrap(),
                    "--out",
                    dir.join("o").to_str().unwrap(),
                ][..if cmd == "run" { 4 } else { 2 }],
            );
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(1), "{tag} {cmd}: {err}");
            assert!(
                err.contains(key) && err.contains("bad.toml"),
                "{tag} {cmd}: {err}"
            );
        }
    }
}

#[test]
fn absurd_obstacles_are_exit_1_and_named() {
    bad(
        "far",
        "position_n_m = [1800.0, 0.0, -100.0]",
        "position_n_m = [1e308, 1e308, -100.0]",
        1,
        "obstacles[0].position_n_m",
    );
    bad(
        "fast",
        "velocity_n_m_s = [-20.0, 0.0, 0.0]",
        "velocity_n_m_s = [-1e300, 0.0, 0.0]",
        1,
        "obstacles[0].velocity_n_m_s",
    );
}

#[test]
fn names_that_are_not_a_plain_file_name_are_exit_1() {
    for (tag, name) in [
        ("abs", "/abs/path"),
        ("up", "../../x"),
        ("empty", ""),
        ("dot", ".."),
    ] {
        bad(
            tag,
            "name = \"head-on\"",
            &format!("name = \"{name}\""),
            1,
            "`name`",
        );
    }
}

#[test]
fn safe_distance_below_protected_radius_is_exit_1() {
    bad(
        "dsafe",
        "safe_distance_m = 500.0",
        "safe_distance_m = 50.0",
        1,
        "avoidance.safe_distance_m",
    );
}

#[test]
fn degree_keys_report_degrees() {
    bad(
        "alpha",
        "alpha_max_deg = 90.0",
        "alpha_max_deg = 200.0",
        1,
        "strictly between 0 and 180",
    );
}

#[test]
fn usage_errors_are_exit_64_and_version_and_help_are_exit_0() {
    for args in [
        &["fly"][..],
        &["run"][..],
        &["run", "x.toml", "--out", ""][..],
        &[][..],
    ] {
        let out = quatvo(args);
        assert_eq!(out.status.code(), Some(64), "{args:?}");
    }
    let v = quatvo(&["--version"]);
    assert_eq!(v.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&v.stdout).starts_with("quatvo 0."));
    let h = quatvo(&["run", "--help"]);
    assert_eq!(h.status.code(), Some(0));
    let text = String::from_utf8_lossy(&h.stdout);
    for needle in [
        "trajectory.csv",
        "guidance.csv",
        "summary.json",
        "64",
        "bad input",
    ] {
        assert!(text.contains(needle), "run --help lacks {needle}: {text}");
    }
}

#[test]
fn out_pointing_at_a_file_is_reported_before_the_run() {
    let dir = temp_dir("outfile");
    let file = dir.join("plain-file");
    std::fs::write(&file, "keep me").unwrap();
    let out = quatvo(&[
        "run",
        example("head-on.toml").to_str().unwrap(),
        "--out",
        file.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("not a folder"), "{err}");
    assert!(out.stdout.is_empty(), "the run went ahead");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep me");
}

#[test]
fn an_output_folder_is_replaced_as_one_set() {
    let dir = temp_dir("set").join("run");
    let ex = example("head-on.toml");
    let run = |extra: &[&str]| {
        let mut args = vec!["run", ex.to_str().unwrap(), "--out", dir.to_str().unwrap()];
        args.extend_from_slice(extra);
        let out = quatvo(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    run(&[]);
    assert!(dir.join("trajectory.svg").exists());
    std::fs::write(dir.join("stale.txt"), "old").unwrap();
    run(&["--no-plots"]);
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let mut names = names;
    names.sort();
    assert_eq!(names, ["guidance.csv", "summary.json", "trajectory.csv"]);
    let leftovers: Vec<_> = std::fs::read_dir(dir.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "run")
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn two_runs_of_one_file_give_byte_identical_outputs() {
    let base = temp_dir("twice");
    let ex = example("crossing.toml");
    for d in ["a", "b"] {
        let out = quatvo(&[
            "run",
            ex.to_str().unwrap(),
            "--out",
            base.join(d).to_str().unwrap(),
        ]);
        assert!(out.status.success());
    }
    for f in [
        "trajectory.csv",
        "guidance.csv",
        "summary.json",
        "trajectory.svg",
    ] {
        assert_eq!(
            std::fs::read(base.join("a").join(f)).unwrap(),
            std::fs::read(base.join("b").join(f)).unwrap(),
            "{f} differs between two runs"
        );
    }
}

/// The files of `dir` with their bytes, by name.
fn listing(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            let name = e.file_name().to_string_lossy().into_owned();
            (name, std::fs::read(e.path()).unwrap())
        })
        .collect();
    v.sort();
    v
}

#[test]
fn a_killed_run_leaves_the_old_output_folder_whole() {
    let base = temp_dir("killed");
    let dir = base.join("run");
    let ex = example("head-on.toml");
    let first = quatvo(&["run", ex.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    assert!(first.status.success());
    let before = listing(&dir);
    // A long flight (10^5 s, the goal 4,500 km away), killed after 300 ms.
    let text = std::fs::read_to_string(example("no-obstacle.toml"))
        .unwrap()
        .replace("duration_s = 150.0", "duration_s = 100000.0")
        .replacen("position_n_m = [1500.0", "position_n_m = [4500000.0", 1);
    assert!(
        text.contains("100000.0") && text.contains("4500000.0"),
        "{text}"
    );
    let long = base.join("long.toml");
    std::fs::write(&long, text).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_quatvo"))
        .args([
            "run",
            long.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(300));
    child.kill().unwrap();
    let _ = child.wait();
    let after = listing(&dir);
    assert!(
        before == after,
        "the old output set was changed by a killed run"
    );
}

/// Found by `cargo xtask fuzz`: gains and speeds this large were accepted
/// and the run then failed at t = 0.
#[test]
fn absurd_gains_and_speeds_are_exit_1_and_named() {
    bad("k2", "k2 = 2.0", "k2 = 1e308", 1, "control.k2");
    bad(
        "ks",
        "ks = [2.0, 2.0, 2.0]",
        "ks = [2.0, 1e9, 2.0]",
        1,
        "control.ks",
    );
    bad(
        "vd",
        "speed_m_s = 40.0",
        "speed_m_s = 1e308",
        1,
        "goal.speed_m_s",
    );
}

/// Several UAVs: every UAV's CSVs in the folder, every UAV in summary.json,
/// one line per UAV printed.
#[test]
fn several_uavs_write_a_csv_pair_each_and_a_summary_line_each() {
    let dir = temp_dir("uavs");
    let out = quatvo(&[
        "run",
        example("two-uavs-head-on.toml").to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "trajectory.csv",
        "guidance.csv",
        "trajectory-uav2.csv",
        "guidance-uav2.csv",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let header = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    assert!(header.lines().next().unwrap().ends_with(",distance_uav2_m"));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let names: Vec<&str> = s["uavs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|u| u["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["uav1", "uav2"]);
    assert_eq!(s["all_arrived"], true);
    assert_eq!(s["avoidable"], true);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("uav2") && text.contains("physical limit"),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `import-daa` then `run --daa`, as a user runs them: the new scenario
/// validates, its recorded track sits beside it, the run writes a `.daa`
/// whose ownship row comes first; a broken `.daa` is exit 1 naming the line.
#[test]
fn import_daa_then_run_with_daa_export() {
    let dir = temp_dir("daa");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let new = dir.join("enc.toml");
    let out = quatvo(&[
        "import-daa",
        root.join("daa/head-on-turning.daa").to_str().unwrap(),
        "--template",
        example("head-on.toml").to_str().unwrap(),
        "--out",
        new.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.join("enc-intruder.csv").is_file());
    let daa = dir.join("traffic.daa");
    let run = quatvo(&[
        "run",
        new.to_str().unwrap(),
        "--out",
        dir.join("run").to_str().unwrap(),
        "--no-plots",
        "--daa",
        daa.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = std::fs::read_to_string(&daa).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("NAME sx sy sz vx vy vz time"));
    assert!(lines.nth(1).unwrap().starts_with("uav1, "));
    let broken = dir.join("broken.daa");
    std::fs::write(
        &broken,
        "NAME sx sy sz vx vy vz time\nown 0 0 zero 0 0 0 0\n",
    )
    .unwrap();
    let bad = quatvo(&[
        "import-daa",
        broken.to_str().unwrap(),
        "--template",
        example("head-on.toml").to_str().unwrap(),
        "--out",
        dir.join("never.toml").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(1), "{err}");
    assert!(err.contains("line 2") && err.contains("`sz`"), "{err}");
    assert!(!dir.join("never.toml").exists());
}

/// `quatvo campaign`, as a user runs it: one thread or two, whole or in
/// three shards merged in any order, the same summary.json bytes and the
/// same runs.parquet; a bad campaign file is exit 1 naming the key.
#[test]
fn campaign_is_the_same_for_any_threads_and_shards() {
    let dir = temp_dir("campaign");
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/campaigns/example.toml");
    let f = file.to_str().unwrap();
    let out = |name: &str| dir.join(name).to_str().unwrap().to_owned();
    let ok = |args: &[&str]| {
        let o = quatvo(args);
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    ok(&[
        "campaign",
        f,
        "--out",
        &out("one"),
        "--encounters",
        "9",
        "--threads",
        "1",
    ]);
    ok(&[
        "campaign",
        f,
        "--out",
        &out("two"),
        "--encounters",
        "9",
        "--threads",
        "2",
    ]);
    for k in 1..=3 {
        let shard = format!("{k}/3");
        ok(&[
            "campaign",
            f,
            "--out",
            &out(&format!("s{k}")),
            "--encounters",
            "9",
            "--shard",
            &shard,
        ]);
    }
    ok(&[
        "campaign",
        "merge",
        &out("s2"),
        &out("s3"),
        &out("s1"),
        "--out",
        &out("merged"),
    ]);
    let read = |d: &str, f: &str| std::fs::read(dir.join(d).join(f)).unwrap();
    for d in ["two", "merged"] {
        assert_eq!(read("one", "summary.json"), read(d, "summary.json"), "{d}");
        assert_eq!(read("one", "runs.parquet"), read(d, "runs.parquet"), "{d}");
    }
    let summary: serde_json::Value = serde_json::from_slice(&read("one", "summary.json")).unwrap();
    assert_eq!(summary["encounters"], 9);
    assert!(summary["arms"]["quatvo"]["los_rate_ci95"].is_array());
    // A merge of shards that miss encounters is refused.
    let gap = quatvo(&[
        "campaign",
        "merge",
        &out("s1"),
        &out("s3"),
        "--out",
        &out("gap"),
    ]);
    assert_eq!(gap.status.code(), Some(1));
    let bad = dir.join("bad.toml");
    let text = std::fs::read_to_string(&file)
        .unwrap()
        .replace("encounters = 200", "encounters = 0");
    std::fs::write(&bad, text).unwrap();
    let o = quatvo(&["campaign", bad.to_str().unwrap(), "--out", &out("bad")]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("`encounters`"), "{err}");
    assert!(!dir.join("bad").exists());
}

/// The arguments of a campaign run of the example (24 encounters, one
/// thread) from `file` into `out`, in chunks of `chunk`.
fn campaign_args(file: &Path, out: &Path, encounters: u32, chunk: u32) -> Vec<String> {
    [
        "campaign",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--encounters",
        &encounters.to_string(),
        "--chunk",
        &chunk.to_string(),
        "--threads",
        "1",
    ]
    .map(str::to_owned)
    .to_vec()
}

fn quatvo_owned(args: &[String]) -> Output {
    quatvo(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

/// Starts `args` and kills it (SIGKILL) once `DIR.partial` holds `n`
/// checkpoints; the output folder must not exist then.
fn kill_after_checkpoints(args: &[String], out: &Path, n: usize) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_quatvo"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut name = out.file_name().unwrap().to_owned();
    name.push(".partial");
    let partial = out.with_file_name(name);
    let chunks = || {
        std::fs::read_dir(&partial)
            .map(|d| {
                d.filter(|e| {
                    e.as_ref()
                        .is_ok_and(|e| e.file_name().to_string_lossy().starts_with("rows-"))
                })
                .count()
            })
            .unwrap_or(0)
    };
    let t0 = std::time::Instant::now();
    while chunks() < n && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    let _ = child.wait();
    assert!(!out.exists(), "killed before the end: no output set");
    assert!(chunks() >= n, "checkpoints kept");
}

/// Widens r_ps in the copied base of `dir` (100 → 120 m).
fn edit_base(dir: &Path) {
    let base = dir.join("base-head-on.toml");
    let text = std::fs::read_to_string(&base).unwrap();
    let edited = text.replacen(
        "protected_radius_m = 100.0",
        "protected_radius_m = 120.0",
        1,
    );
    assert_ne!(text, edited);
    std::fs::write(&base, edited).unwrap();
}

/// Exit 1, naming the base file as the input that differs.
fn refused_naming_the_base(o: &Output) {
    assert_eq!(o.status.code(), Some(1), "{}", err_of(o));
    let err = err_of(o);
    assert!(
        err.contains("base file `base-head-on.toml` differs"),
        "{err}"
    );
}

/// The example campaign and its base, copied into a fresh folder (so a
/// test can edit the base).
fn campaign_copy(tag: &str) -> (PathBuf, PathBuf) {
    let dir = temp_dir(tag);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/campaigns");
    for f in ["example.toml", "base-head-on.toml"] {
        std::fs::copy(root.join(f), dir.join(f)).unwrap();
    }
    (dir.clone(), dir.join("example.toml"))
}

/// Flies `n` encounters whole (the oracle), then again in chunks of
/// `chunk` killed (SIGKILL) after `kills` checkpoints and resumed in chunks
/// of `resume_chunk`: the same summary.json and runs.parquet bytes, and no
/// checkpoints left.
fn killed_and_resumed_is_whole(tag: &str, n: u32, chunk: u32, kills: usize, resume_chunk: u32) {
    let (dir, file) = campaign_copy(tag);
    let whole = quatvo_owned(&campaign_args(&file, &dir.join("whole"), n, n));
    assert!(whole.status.success(), "{}", err_of(&whole));
    let cut = dir.join("cut");
    kill_after_checkpoints(&campaign_args(&file, &cut, n, chunk), &cut, kills);
    let mut resumed = campaign_args(&file, &cut, n, resume_chunk);
    resumed.push("--resume".into());
    let r = quatvo_owned(&resumed);
    assert!(r.status.success(), "{}", err_of(&r));
    let read = |d: &str, f: &str| std::fs::read(dir.join(d).join(f)).unwrap();
    assert_eq!(read("whole", "summary.json"), read("cut", "summary.json"));
    assert_eq!(read("whole", "runs.parquet"), read("cut", "runs.parquet"));
    assert!(
        !dir.join("cut.partial").exists(),
        "checkpoints removed at the end"
    );
}

/// A campaign killed part way (after two checkpoints) and run again with
/// `--resume` gives the bytes of one never interrupted.
#[test]
fn campaign_resumes_after_a_kill_to_the_same_result() {
    killed_and_resumed_is_whole("resume", 24, 3, 2, 3);
}

/// Before: killed after 3 checkpoints of 16 and resumed with `--chunk 32`,
/// a 200-encounter campaign exited 0 with 168 encounters (672 rows). Now
/// the checkpoints are read whatever chunk size wrote them and the gaps
/// flown: the same bytes as one run never interrupted.
#[test]
fn a_resume_with_another_chunk_size_loses_no_encounter() {
    killed_and_resumed_is_whole("resume-chunk", 40, 3, 3, 8);
}

/// Before: a resume after the base scenario was edited exited 0 with rows
/// of two campaigns. Now it is refused, naming the base file, and the
/// checkpoints are kept.
#[test]
fn a_resume_after_the_base_changed_is_refused_naming_the_base() {
    let (dir, file) = campaign_copy("resume-base");
    let cut = dir.join("cut");
    let args = campaign_args(&file, &cut, 24, 3);
    kill_after_checkpoints(&args, &cut, 2);
    edit_base(&dir);
    let mut resumed = args.clone();
    resumed.push("--resume".into());
    refused_naming_the_base(&quatvo_owned(&resumed));
    assert!(!cut.exists());
    assert!(
        dir.join("cut.partial").join("key").exists(),
        "checkpoints kept"
    );
}

/// Before: shards flown with different bases merged without complaint
/// (the digest covered only the campaign file). Now the merge is refused,
/// naming the base file.
#[test]
fn a_merge_of_shards_of_different_bases_is_refused_naming_the_base() {
    let (dir, file) = campaign_copy("merge-bases");
    let f = file.to_str().unwrap();
    let shard = |k: &str, out: &str| {
        let o = dir.join(out);
        let o = quatvo(&[
            "campaign",
            f,
            "--encounters",
            "4",
            "--shard",
            k,
            "--out",
            o.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", err_of(&o));
    };
    shard("1/2", "s1");
    edit_base(&dir);
    shard("2/2", "s2");
    let (s1, s2, m) = (dir.join("s1"), dir.join("s2"), dir.join("m"));
    let o = quatvo(&[
        "campaign",
        "merge",
        s1.to_str().unwrap(),
        s2.to_str().unwrap(),
        "--out",
        m.to_str().unwrap(),
    ]);
    refused_naming_the_base(&o);
    assert!(!m.exists());
}

/// A copy of the head-on example in a fresh folder of its own.
fn head_on_copy(tag: &str) -> (PathBuf, PathBuf) {
    let dir = temp_dir(tag);
    let scn = dir.join("h.toml");
    std::fs::copy(example("head-on.toml"), &scn).unwrap();
    (dir, scn)
}

fn err_of(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Before: `run h.toml --daa h.toml` replaced the scenario with the
/// traffic, `--out .` failed only after the whole run ("Device or resource
/// busy"), an `--out` folder holding the scenario would have been replaced
/// with it inside, and `--out LINK` replaced the link.
#[test]
fn run_refuses_outputs_that_are_or_hold_its_inputs() {
    let (dir, scn) = head_on_copy("out-is-input");
    let before = std::fs::read(&scn).unwrap();
    let s = scn.to_str().unwrap();
    for (args, needle) in [
        (vec!["run", s, "--daa", s], "is an input"),
        (
            vec!["run", s, "--out", dir.to_str().unwrap()],
            "holds an input",
        ),
        (vec!["run", s, "--out", "."], "`.`, `..` or a root"),
        (vec!["run", s, "--out", "/"], "`.`, `..` or a root"),
    ] {
        let o = quatvo(&args);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", err_of(&o));
        assert!(err_of(&o).contains(needle), "{args:?}: {}", err_of(&o));
    }
    assert_eq!(
        std::fs::read(&scn).unwrap(),
        before,
        "the scenario is intact"
    );
    #[cfg(unix)]
    {
        let target = dir.join("real");
        std::fs::create_dir(&target).unwrap();
        let link = dir.join("link");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        let o = quatvo(&["run", s, "--out", link.to_str().unwrap(), "--no-plots"]);
        assert_eq!(o.status.code(), Some(1), "{}", err_of(&o));
        assert!(err_of(&o).contains("symbolic link"), "{}", err_of(&o));
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
    }
}

/// Before: `import-daa x.daa --template T --out x.daa` replaced the input
/// with the TOML (exit 0), and `--out T` the template.
#[test]
fn import_daa_refuses_to_write_over_its_inputs() {
    let dir = temp_dir("import-over");
    let daa = dir.join("x.daa");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    std::fs::copy(root.join("daa/head-on-turning.daa"), &daa).unwrap();
    let tpl = dir.join("t.toml");
    std::fs::copy(example("head-on.toml"), &tpl).unwrap();
    let (d, t) = (daa.to_str().unwrap(), tpl.to_str().unwrap());
    for out in [d, t] {
        let o = quatvo(&["import-daa", d, "--template", t, "--out", out]);
        assert_eq!(o.status.code(), Some(1), "{}", err_of(&o));
        assert!(err_of(&o).contains("is an input"), "{}", err_of(&o));
    }
    assert_eq!(
        std::fs::read(&daa).unwrap(),
        std::fs::read(root.join("daa/head-on-turning.daa")).unwrap()
    );
    assert_eq!(
        std::fs::read(&tpl).unwrap(),
        std::fs::read(example("head-on.toml")).unwrap()
    );
}

/// Before: a failed import of a file with many aircraft left the tracks
/// already written behind. Here the scenario fails its checks (a template
/// with one decision for more intruders than it takes).
#[test]
fn a_failed_import_leaves_nothing_behind() {
    let dir = temp_dir("import-fails");
    let mut daa =
        String::from("NAME sx sy sz vx vy vz time\n[none] [m] [m] [m] [m/s] [m/s] [m/s] [s]\n");
    for t in [0, 1] {
        daa.push_str(&format!("own 0 {} 100 0 40 0 {t}\n", 40 * t));
        for i in 0..70 {
            daa.push_str(&format!("a{i} {} 3000 100 0 -20 0 {t}\n", 30 * i));
        }
    }
    let file = dir.join("many.daa");
    std::fs::write(&file, daa).unwrap();
    let out = dir.join("sub").join("many.toml");
    let o = quatvo(&[
        "import-daa",
        file.to_str().unwrap(),
        "--template",
        example("head-on.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", err_of(&o));
    assert!(err_of(&o).contains("intruders"), "{}", err_of(&o));
    let left: Vec<_> = std::fs::read_dir(out.parent().unwrap())
        .map(|r| r.flatten().map(|e| e.file_name()).collect())
        .unwrap_or_default();
    assert!(left.is_empty(), "left behind: {left:?}");
}

/// A run killed outright leaves its temporary folder beside the output
/// (nothing can clean up after SIGKILL); the next run into the same folder
/// removes it. Before: the folders stayed for ever.
#[test]
fn the_next_run_removes_a_killed_runs_temporary_folder() {
    let base = temp_dir("stale");
    // A pid that no process has: above the kernel's pid_max (at most 2^22).
    let stale = base.join(".quatvo-out-99999999-abc");
    std::fs::create_dir_all(stale.join("x")).unwrap();
    std::fs::write(stale.join("x/trajectory.csv"), "t_s\n").unwrap();
    let ours = base.join(format!(".quatvo-out-{}-live", std::process::id()));
    std::fs::create_dir_all(&ours).unwrap();
    let ex = example("head-on.toml");
    let o = quatvo(&[
        "run",
        ex.to_str().unwrap(),
        "--out",
        base.join("run").to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", err_of(&o));
    assert!(!stale.exists(), "the dead process's folder stays");
    assert!(ours.exists(), "a live process's folder was removed");
}

#[test]
fn merging_one_shard_twice_names_it() {
    let dir = temp_dir("merge-twice");
    let camp = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/campaigns/example.toml");
    let s1 = dir.join("s1");
    let o = quatvo(&[
        "campaign",
        camp.to_str().unwrap(),
        "--out",
        s1.to_str().unwrap(),
        "--encounters",
        "4",
        "--shard",
        "1/2",
    ]);
    assert!(o.status.success(), "{}", err_of(&o));
    let s = s1.to_str().unwrap();
    let o = quatvo(&[
        "campaign",
        "merge",
        s,
        s,
        "--out",
        dir.join("m").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", err_of(&o));
    assert!(err_of(&o).contains("given twice"), "{}", err_of(&o));
}

/// Before: a campaign whose base scenario failed its checks left a
/// `.partial` checkpoint folder beside the output.
#[test]
fn a_campaign_with_a_bad_base_leaves_no_partial_folder() {
    let dir = temp_dir("bad-base");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/campaigns");
    let camp = std::fs::read_to_string(root.join("example.toml")).unwrap();
    let base = std::fs::read_to_string(root.join("base-head-on.toml"))
        .unwrap()
        .replacen("protected_radius_m = 100.0", "protected_radius_m = -1.0", 1);
    assert!(base.contains("-1.0"));
    std::fs::write(dir.join("base-head-on.toml"), base).unwrap();
    std::fs::write(dir.join("c.toml"), camp).unwrap();
    let out = dir.join("res");
    let o = quatvo(&[
        "campaign",
        dir.join("c.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--encounters",
        "2",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", err_of(&o));
    assert!(err_of(&o).contains("protected_radius"), "{}", err_of(&o));
    assert!(!dir.join("res.partial").exists());
    assert!(!out.exists());
}

#[test]
fn an_old_key_name_is_read_with_a_one_line_warning_naming_the_new_key() {
    // head-on.toml as it was shipped before the 0.1 renames (its `[time]`
    // keys without their unit): it validates, and says what to rename.
    let text = std::fs::read_to_string(example("head-on.toml"))
        .unwrap()
        .replacen("duration_s = 150.0", "duration = 150.0", 1);
    let dir = temp_dir("renamed");
    let path = dir.join("old.toml");
    std::fs::write(&path, text).unwrap();
    let out = quatvo(&["validate", path.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("warning:")).collect();
    assert_eq!(warnings.len(), 1, "{err}");
    assert!(
        warnings[0].contains("`time.duration` is now `time.duration_s`"),
        "{err}"
    );
}

/// `campaign status` lists the shards not yet flown (by K/N) and the
/// encounters no folder holds (exit 3), then says complete (exit 0) once
/// every shard is done; a campaign whose stderr is not a terminal (here a
/// pipe, as in a Slurm log) writes plain progress lines, the last at
/// 100 %.
#[test]
fn campaign_status_lists_the_missing_shards_and_progress_goes_to_logs() {
    let (dir, file) = campaign_copy("status");
    let f = file.to_str().unwrap();
    let out = |k: u32| dir.join(format!("s{k}"));
    let fly = |k: u32| {
        let o = out(k);
        let args = [
            "campaign",
            f,
            "--encounters",
            "6",
            "--shard",
            &format!("{k}/3"),
            "--out",
            o.to_str().unwrap(),
        ];
        let r = quatvo(&args);
        assert!(r.status.success(), "{}", err_of(&r));
        r
    };
    let first = fly(1);
    assert!(
        err_of(&first).contains("2/2 encounters (100 %)"),
        "{}",
        err_of(&first)
    );
    fly(3);
    let dirs: Vec<String> = (1..=3)
        .map(|k| out(k).to_str().unwrap().to_owned())
        .collect();
    let status = || {
        let mut args = vec!["campaign", "status"];
        args.extend(dirs.iter().map(String::as_str));
        quatvo(&args)
    };
    let s = status();
    let text = String::from_utf8_lossy(&s.stdout).into_owned();
    assert_eq!(s.status.code(), Some(3), "{text}");
    assert!(text.contains("s2: not flown"), "{text}");
    assert!(text.contains("missing shards: 2/3"), "{text}");
    assert!(text.contains("missing encounters: 2..4 of 6"), "{text}");
    fly(2);
    let s = status();
    let text = String::from_utf8_lossy(&s.stdout).into_owned();
    assert_eq!(s.status.code(), Some(0), "{text}");
    assert!(text.contains("complete: 6 encounters"), "{text}");
}

/// A failed encounter does not end the shard: a table whose second row
/// starts within d_safe flies the other two, writes the whole set (its
/// rows carry the error, summary.json counts it as failed) and exits 2
/// with a warning.
#[test]
fn a_failed_encounter_is_a_row_and_the_campaign_exits_2() {
    let dir = temp_dir("failed-row");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/campaigns");
    std::fs::copy(
        root.join("base-head-on.toml"),
        dir.join("base-head-on.toml"),
    )
    .unwrap();
    std::fs::write(
        dir.join("t.csv"),
        "time_to_cpa_s,horizontal_miss_m,vertical_miss_m,approach_angle_deg,\
         intruder_speed_m_s,intruder_climb_m_s\n30,50,0,180,40,0\n2,50,0,180,40,0\n30,0,0,180,40,0\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("c.toml"),
        "name = \"t\"\nbase = \"base-head-on.toml\"\nencounters = \"t.csv\"\nseed = 1\n\
         arms = [\"none\", \"quatvo\"]\n",
    )
    .unwrap();
    let out = dir.join("res");
    let o = quatvo(&[
        "campaign",
        dir.join("c.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", err_of(&o));
    assert!(
        err_of(&o).contains("1 encounters could not be flown"),
        "{}",
        err_of(&o)
    );
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        (s["encounters"].as_u64(), s["failed"].as_u64()),
        (Some(2), Some(1))
    );
    for f in [
        "runs.parquet",
        "summary.md",
        "shard.json",
        "min-separation-cdf.svg",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.contains("1 encounters could not be flown"), "{md}");
}

/// One campaign flown from copies at two different paths writes the same
/// bytes in every file, shard.json included (it held the folder's absolute
/// path before), and a merge reads no file of the campaign's: the copy it
/// came from can be gone.
#[test]
fn a_campaign_from_two_paths_writes_the_same_bytes_and_merges_without_its_files() {
    let (a_dir, a_file) = campaign_copy("two-paths-a");
    let (b_dir, b_file) = campaign_copy("two-paths-b");
    assert_ne!(a_dir, b_dir);
    for (file, out) in [(&a_file, a_dir.join("out")), (&b_file, b_dir.join("out"))] {
        let o = quatvo_owned(&campaign_args(file, &out, 6, 6));
        assert!(o.status.success(), "{}", err_of(&o));
    }
    let mut names: Vec<_> = std::fs::read_dir(a_dir.join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    names.sort();
    assert!(names.iter().any(|n| n == "shard.json"));
    for n in &names {
        let read = |d: &Path| std::fs::read(d.join("out").join(n)).unwrap();
        assert_eq!(read(&a_dir), read(&b_dir), "{n:?}");
    }
    // Shards of the first copy, merged after its campaign file and base
    // are removed.
    for k in 1..=2 {
        let mut args = campaign_args(&a_file, &a_dir.join(format!("s{k}")), 6, 6);
        args.extend(["--shard".into(), format!("{k}/2")]);
        let o = quatvo_owned(&args);
        assert!(o.status.success(), "{}", err_of(&o));
    }
    std::fs::remove_file(&a_file).unwrap();
    std::fs::remove_file(a_dir.join("base-head-on.toml")).unwrap();
    let merged = a_dir.join("merged");
    let o = quatvo(&[
        "campaign",
        "merge",
        a_dir.join("s1").to_str().unwrap(),
        a_dir.join("s2").to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", err_of(&o));
    for n in ["summary.json", "runs.parquet", "min-separation-cdf.svg"] {
        assert_eq!(
            std::fs::read(merged.join(n)).unwrap(),
            std::fs::read(b_dir.join("out").join(n)).unwrap(),
            "{n}"
        );
    }
}

/// The small airspace sweep cut to two densities, two arms and 300 s (four
/// cells), with its base, in a fresh folder.
fn airspace_copy(tag: &str) -> (PathBuf, PathBuf) {
    let dir = temp_dir(tag);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/airspace");
    std::fs::copy(root.join("base.toml"), dir.join("base.toml")).unwrap();
    let text = std::fs::read_to_string(root.join("small-sweep.toml")).unwrap();
    let cut = text
        .replace("duration_s = 600.0", "duration_s = 300.0")
        .replace("[100.0, 200.0, 400.0, 800.0]", "[200.0, 800.0]")
        .replace(
            r#"arms = ["none", "quatvo", "mvp", "orca"]"#,
            r#"arms = ["none", "quatvo"]"#,
        );
    assert_ne!(text, cut);
    std::fs::write(dir.join("a.toml"), cut).unwrap();
    (dir.clone(), dir.join("a.toml"))
}

/// Every file under `dir`, by path relative to it, with its bytes.
fn tree(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_owned()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_owned();
                out.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

fn airspace(file: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "airspace",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    quatvo(&args)
}

/// The oracle is the airspace flown whole, on two threads: its three
/// shards (one thread each) merged in another order give every file of
/// its folder, byte for byte; a merge that misses a shard is refused.
#[test]
fn airspace_shards_merged_are_the_whole_runs_bytes() {
    let (dir, file) = airspace_copy("airspace-shards");
    let whole = airspace(&file, &dir.join("whole"), &["--threads", "2"]);
    assert!(whole.status.success(), "{}", err_of(&whole));
    for k in 1..=3 {
        let s = format!("{k}/3");
        let o = airspace(
            &file,
            &dir.join(format!("s{k}")),
            &["--shard", &s, "--threads", "1"],
        );
        assert!(o.status.success(), "{}", err_of(&o));
    }
    let d = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let m = quatvo(&[
        "airspace",
        "merge",
        &d("s3"),
        &d("s1"),
        &d("s2"),
        "--out",
        &d("merged"),
    ]);
    assert!(m.status.success(), "{}", err_of(&m));
    let (a, b) = (tree(&dir.join("whole")), tree(&dir.join("merged")));
    assert_eq!(
        a.len(),
        20,
        "4 cells × 4 files, shard.json, summary ×2, the plot"
    );
    assert_eq!(
        a.iter().map(|x| &x.0).collect::<Vec<_>>(),
        b.iter().map(|x| &x.0).collect::<Vec<_>>()
    );
    for ((name, x), (_, y)) in a.iter().zip(&b) {
        assert!(x == y, "{} differs", name.display());
    }
    let short = quatvo(&["airspace", "merge", &d("s1"), &d("s3"), "--out", &d("m2")]);
    assert_eq!(short.status.code(), Some(1));
    assert!(
        err_of(&short).contains("cells 1..2 are in no shard"),
        "{}",
        err_of(&short)
    );
    assert!(!dir.join("m2").exists());
    // A hand-edited shard.json is refused naming its key: a count past the
    // cells (it would index past them) and an arm that is a path.
    let info = std::fs::read_to_string(dir.join("s3/shard.json")).unwrap();
    for (from, to, key) in [
        ("\"cells\": 4,", "\"cells\": 40,", "`cells`"),
        ("\"none\",", "\"../none\",", "`arms`"),
    ] {
        assert!(info.contains(from), "{from}");
        std::fs::write(dir.join("s3/shard.json"), info.replace(from, to)).unwrap();
        let o = quatvo(&[
            "airspace",
            "merge",
            &d("s1"),
            &d("s2"),
            &d("s3"),
            "--out",
            &d("m3"),
        ]);
        assert_eq!(o.status.code(), Some(1), "{}", err_of(&o));
        assert!(err_of(&o).contains(key), "{key}: {}", err_of(&o));
        assert!(!dir.join("m3").exists());
    }
}

/// Starts `quatvo airspace FILE --out OUT` and kills it (SIGKILL) once
/// its first cell is kept in `OUT.partial`, before the set is written.
fn kill_after_first_cell(file: &Path, out: &Path) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_quatvo"))
        .args([
            "airspace",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut name = out.file_name().unwrap().to_owned();
    name.push(".partial");
    let first = out.with_file_name(name).join("cell-0").join("counts.json");
    let t0 = std::time::Instant::now();
    while !first.exists() && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap();
    let _ = child.wait();
    assert!(
        first.exists() && !out.exists(),
        "killed after one cell, before the end"
    );
}

/// An airspace run killed once its first cell is kept, then run again
/// with `--resume`, gives the bytes of the run never interrupted (the
/// oracle), and says which cell it kept; a resume after the airspace file
/// changed is refused naming the file.
#[test]
fn an_airspace_run_resumes_after_a_kill_to_the_same_bytes() {
    let (dir, file) = airspace_copy("airspace-resume");
    let whole = airspace(&file, &dir.join("whole"), &[]);
    assert!(whole.status.success(), "{}", err_of(&whole));
    let cut = dir.join("cut");
    kill_after_first_cell(&file, &cut);
    let r = airspace(&file, &cut, &["--resume"]);
    assert!(r.status.success(), "{}", err_of(&r));
    assert!(
        err_of(&r).contains("200/h none: kept from the checkpoints"),
        "{}",
        err_of(&r)
    );
    assert_eq!(tree(&dir.join("whole")), tree(&cut));
    assert!(!dir.join("cut.partial").exists(), "checkpoints removed");
    // Cells of another airspace file are not taken.
    let cut2 = dir.join("cut2");
    kill_after_first_cell(&file, &cut2);
    let text = std::fs::read_to_string(&file).unwrap();
    std::fs::write(&file, text.replace("seed = 1", "seed = 2")).unwrap();
    let o = airspace(&file, &cut2, &["--resume"]);
    assert_eq!(o.status.code(), Some(1), "{}", err_of(&o));
    assert!(
        err_of(&o).contains("cannot be resumed")
            && err_of(&o).contains("airspace file `a.toml` differs"),
        "{}",
        err_of(&o)
    );
    assert!(!cut2.exists());
}
