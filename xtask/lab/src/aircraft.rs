//! The aircraft variants the reproduction flies besides the calibrated
//! `paper-uav`: the set's own drag (`paper-uav-uncalibrated`) at any C_D0.
//! `reproduce` flies it for the uncalibrated column and `calibrate` bisects
//! on it.

use quatvo_dynamics::AircraftParams;
use quatvo_sim::SimConfig;

/// The set's own parasitic drag, kept in `paper-uav-uncalibrated`.
pub const UNCALIBRATED_CD0: f64 = 0.0437;

/// `s` flown with `paper-uav-uncalibrated` and C_D0 = `cd0` (the
/// scenario's limits kept).
pub fn with_uncalibrated(s: &SimConfig, cd0: f64) -> Result<SimConfig, String> {
    let mut p = AircraftParams::builtin("paper-uav-uncalibrated").map_err(|e| e.to_string())?;
    p.aero.c_drag_0 = cd0;
    let mut b = s.to_builder();
    for u in &mut b.uavs {
        p.limits = u.params.limits;
        u.params = p.clone();
    }
    b.build().map_err(|e| e.to_string())
}
