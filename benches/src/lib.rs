//! `quatvo-benches`: its `benches/` are the criterion benches (`cargo
//! bench -p quatvo-benches`): `plant_step`, `avoidance` (beside dodgy_3d's
//! ORCA) and `closed_loop`; its `examples/` fly one case of a bench for an
//! instruction counter. They live in their own package so that `cargo test
//! --workspace` builds neither criterion nor dodgy_3d. The library holds
//! only what a bench and its example share: [`without_paper_choices`].

/// The keys `scenarios/paper/sim1.toml` sets to state the paper's choices
/// where a new file's default differs (its comments say which).
pub const PAPER_CHOICE_KEYS: [&str; 6] = [
    "lookahead_time_s",
    "kinodynamic",
    "protect",
    "intent",
    "destination_frame",
    "bank_to_turn",
];

/// `text` with the lines that set [`PAPER_CHOICE_KEYS`] left out, so that
/// each of those keys takes its default, as in a new scenario file.
///
/// # Panics
/// If `text` does not set each of those keys once: the bench would then
/// measure something other than it says.
#[must_use]
pub fn without_paper_choices(text: &str) -> String {
    let sets = |line: &str, key: &str| line.split_once('=').is_some_and(|(k, _)| k.trim() == key);
    for key in PAPER_CHOICE_KEYS {
        let n = text.lines().filter(|l| sets(l, key)).count();
        assert_eq!(n, 1, "the scenario sets `{key}` {n} times, not once");
    }
    let kept = text
        .lines()
        .filter(|l| !PAPER_CHOICE_KEYS.iter().any(|k| sets(l, k)));
    kept.map(|l| format!("{l}\n")).collect()
}

/// [`without_paper_choices`] with `protect = "well-clear"`: a new file's
/// defaults with the most expensive protected volume (D51).
#[must_use]
pub fn defaults_well_clear(text: &str) -> String {
    without_paper_choices(text).replacen("[avoidance]", "[avoidance]\nprotect = \"well-clear\"", 1)
}
