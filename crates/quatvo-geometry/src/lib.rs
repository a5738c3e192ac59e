//! `quatvo-geometry`: the pure geometry of the paper's §3 (to be filled in by
//! the geometry issue): VO cones (eqs. 10–13), membership (eq. 14), avoidance
//! planes (eq. 16), conic sections and their shape (eqs. 17–19), avoidance
//! velocities (eqs. 22–23) and the safe-distance bound (eq. 24). It knows
//! nothing about aircraft, time stepping or files.
