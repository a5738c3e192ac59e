//! `quatvo-control`: the paper's §5 control laws (to be filled in by the
//! closed-loop issue): the backstepping speed law of eqs. 40–44 giving the
//! thrust T_x, and the sliding-mode attitude law of eqs. 46–51 giving the
//! surface deflections u₂ through A⁻¹. It uses the aircraft model functions
//! of `quatvo-dynamics` and knows nothing about guidance, obstacles or files;
//! it never depends on `quatvo-guidance`.
