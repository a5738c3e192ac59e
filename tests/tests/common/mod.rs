//! Helpers shared by the cross-crate tests: the shipped scenarios, by path
//! under `scenarios/`, and the generator's check of a drawn encounter.
#![allow(dead_code)] // not every helper is used by every build of the tests

use quatvo_io::ScenarioFile;
use std::path::{Path, PathBuf};

/// `scenarios/<rel>`.
pub fn scenario_path(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios")
        .join(rel)
}

/// The parsed (not yet validated) file `scenarios/<rel>`.
pub fn load_raw(rel: &str) -> ScenarioFile {
    let text = std::fs::read_to_string(scenario_path(rel)).unwrap();
    toml::from_str(&text).unwrap()
}

/// The primer's check of a generator: the unequipped arm's horizontal
/// closest approach `o` is the drawn horizontal miss of `d`, and the
/// vertical separation there the drawn vertical miss, within 1 m; the
/// message, prefixed by `at`, gives both.
pub fn assert_meets_draw(
    at: &str,
    d: &quatvo_campaign::Draw,
    o: &quatvo_campaign::encounter::Outcome,
) -> String {
    let at = format!(
        "{at}: drawn h {:.2} v {:.2}; measured h {:.2} v {:.2}",
        d.horizontal_miss_m, d.vertical_miss_m, o.min_horizontal_m, o.vertical_at_horizontal_cpa_m
    );
    assert!(
        (o.min_horizontal_m - d.horizontal_miss_m).abs() < 1.0,
        "{at}"
    );
    assert!(
        (o.vertical_at_horizontal_cpa_m - d.vertical_miss_m).abs() < 1.0,
        "{at}"
    );
    at
}

/// NED to parry3d's frame, whose cylinder axis is y: (n, e, d) → (n, d, e).
pub fn to_parry(v: glam::DVec3) -> glam::DVec3 {
    glam::DVec3::new(v.x, v.z, v.y)
}

/// Whether the UAV at the origin, moving at `w` (m/s) relative to an
/// intruder at `p` (m, NED), ever meets the vertical cylinder of radius
/// `radius_m` and half-height `half_height_m` about it, by parry3d's
/// intersection test of its `Cylinder` against the segment of the relative
/// path that can lie inside the cylinder's bounding sphere (later than
/// (|p| + r)/|w| the path is farther than r). Not parry's `cast_ray`: its
/// GJK ray cast misses some rays that parry's own point queries put
/// inside (docs/history.md, "A property case that parry3d's ray cast
/// gets wrong").
pub fn parry_path_meets_cylinder(
    radius_m: f64,
    half_height_m: f64,
    p: glam::DVec3,
    w: glam::DVec3,
) -> bool {
    use parry3d_f64::math::Pose;
    use parry3d_f64::query::{PointQuery, intersection_test};
    use parry3d_f64::shape::{Cylinder, Segment};
    let shape = Cylinder::new(half_height_m, radius_m);
    let start = to_parry(-p);
    let speed = w.length();
    if speed == 0.0 {
        return shape.contains_point(&Pose::IDENTITY, start);
    }
    let t_end = (p.length() + radius_m.hypot(half_height_m)) / speed;
    let segment = Segment::new(start, start + to_parry(w) * t_end);
    intersection_test(&Pose::IDENTITY, &shape, &Pose::IDENTITY, &segment)
        .expect("parry3d tests a cylinder against a segment")
        .intersecting
}
