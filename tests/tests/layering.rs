//! Tidy check: the layer rule of docs/ARCHITECTURE.md. A workspace crate may
//! depend (normally or for builds) only on crates of strictly lower layers;
//! control and guidance share a layer and must not depend on each other;
//! guidance never depends on the plant (quatvo-dynamics). The Python
//! package (python/, quatvo-python) is of the top layer, beside the binary.
//! Read from `cargo metadata`.

use std::collections::BTreeMap;
use std::process::Command;

/// Layer of each workspace package, lowest first.
fn layer(name: &str) -> Option<u32> {
    Some(match name {
        "quatvo-math" => 1,
        "quatvo-geometry" => 2,
        "quatvo-dynamics" => 3,
        "quatvo-control" | "quatvo-guidance" => 4,
        "quatvo-sim" => 5,
        // The file formats of the I/O-free sim, above it.
        "quatvo-io" => 6,
        "quatvo-campaign" => 7,
        // The top layer: the binary, the tasks and the Python package.
        "quatvo-cli" | "xtask" | "xtask-lab" | "quatvo-python" => 8,
        "quatvo-tests" | "quatvo-benches" => 9,
        _ => return None,
    })
}

/// Runs `cargo <args>` in the workspace and returns its standard output.
fn cargo(args: &[&str]) -> Vec<u8> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "cargo {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// The workspace's own packages, as `cargo metadata` gives them.
fn metadata() -> serde_json::Value {
    let stdout = cargo(&[
        "metadata",
        "--format-version",
        "1",
        "--no-deps",
        "--offline",
    ]);
    serde_json::from_slice(&stdout).unwrap()
}

#[test]
fn crates_depend_only_on_lower_layers() {
    let meta = metadata();
    let packages = meta["packages"].as_array().unwrap();
    let mut seen = BTreeMap::new();
    let mut violations = Vec::new();
    for pkg in packages {
        let name = pkg["name"].as_str().unwrap();
        let Some(own) = layer(name) else {
            violations.push(format!(
                "{name} has no layer: add it to this test and docs/ARCHITECTURE.md"
            ));
            continue;
        };
        seen.insert(name.to_owned(), own);
        for dep in pkg["dependencies"].as_array().unwrap() {
            let dep_name = dep["name"].as_str().unwrap();
            let kind = dep["kind"].as_str().unwrap_or("normal");
            if kind == "dev" {
                continue;
            }
            if name == "quatvo-guidance" && dep_name == "quatvo-dynamics" {
                violations.push(
                    "quatvo-guidance depends on quatvo-dynamics: guidance sees kinematic state, \
                     never the plant"
                        .into(),
                );
            }
            if let Some(l) = layer(dep_name)
                && l >= own
            {
                violations.push(format!(
                    "{name} (layer {own}) depends on {dep_name} (layer {l})"
                ));
            }
        }
    }
    assert!(
        violations.is_empty(),
        "layer violations:\n{}",
        violations.join("\n")
    );
    for expected in [
        "quatvo-math",
        "quatvo-geometry",
        "quatvo-dynamics",
        "quatvo-control",
        "quatvo-guidance",
        "quatvo-sim",
        "quatvo-io",
        "quatvo-campaign",
        "quatvo-cli",
        "xtask",
        "xtask-lab",
        "quatvo-python",
    ] {
        assert!(
            seen.contains_key(expected),
            "{expected} is missing from the workspace"
        );
    }
}

#[test]
fn one_glam_in_the_normal_dependency_tree_but_dodgy_3ds() {
    // glam 0.33, the version parry3d-f64 0.31 uses, for all of quatvo's own
    // code. dodgy_3d 0.5 (the ORCA baseline of the campaign's `orca` arm,
    // docs/deviations.md D39) brings glam 0.29: allowed only as dodgy_3d's
    // own dependency.
    let stdout = cargo(&[
        "tree",
        "-e",
        "normal",
        "--workspace",
        "--offline",
        "--prefix",
        "none",
    ]);
    let text = String::from_utf8_lossy(&stdout);
    let mut glams: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("glam v"))
        .map(|l| l.split(' ').nth(1).unwrap())
        .collect();
    glams.sort_unstable();
    glams.dedup();
    assert!(glams.iter().any(|g| g.starts_with("v0.33.")), "{glams:?}");
    for g in glams.iter().filter(|g| !g.starts_with("v0.33.")) {
        let spec = format!("glam@{}", &g[1..]);
        let inv = cargo(&[
            "tree",
            "-e",
            "normal",
            "--workspace",
            "--offline",
            "--prefix",
            "depth",
            "-i",
            &spec,
        ]);
        let inv = String::from_utf8_lossy(&inv);
        let users: Vec<&str> = inv
            .lines()
            .filter_map(|l| l.strip_prefix('1'))
            .map(|l| l.split(' ').next().unwrap_or(""))
            .collect();
        assert_eq!(users, ["dodgy_3d"], "glam {g} is used by {users:?}");
    }
}

/// The core flies without I/O (docs/ARCHITECTURE.md): quatvo-sim depends
/// on no file-format or file-system crate, and its sources never touch the
/// file system, the network or a writer; quatvo-io, the layer above, does.
#[test]
fn the_sim_crate_does_no_io() {
    let meta = metadata();
    let sim = meta["packages"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "quatvo-sim")
        .expect("quatvo-sim is in the workspace");
    let io_crates = [
        "toml",
        "csv",
        "plotters",
        "tempfile",
        "serde_json",
        "parquet",
    ];
    let deps: Vec<&str> = sim["dependencies"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|d| d["kind"].is_null())
        .filter_map(|d| d["name"].as_str())
        .filter(|n| io_crates.contains(n))
        .collect();
    assert!(deps.is_empty(), "quatvo-sim depends on {deps:?}");
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates/quatvo-sim/src");
    let mut found = Vec::new();
    // Every file of the crate's src/, its module folders included.
    let (mut files, mut dirs) = (Vec::new(), vec![src]);
    while let Some(d) = dirs.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path);
            } else {
                files.push(path);
            }
        }
    }
    assert!(
        files.iter().any(|f| f.ends_with("airspace/pairs.rs")),
        "the walk reaches sub-folders"
    );
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        for needle in [
            "std::fs",
            "std::net",
            "std::io::Write",
            "std::io::Read",
            "File::open",
            "File::create",
        ] {
            if text.contains(needle) {
                found.push(format!("{}: {needle}", path.display()));
            }
        }
    }
    assert!(found.is_empty(), "I/O in quatvo-sim:\n{}", found.join("\n"));
}
