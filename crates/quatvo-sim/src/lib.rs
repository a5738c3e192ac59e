//! `quatvo-sim`: the closed loop (to be filled in by the closed-loop issue):
//! plant, control and guidance at their three rates, constant-velocity
//! obstacles, the recorder, the metrics and the scenario-file schema.
