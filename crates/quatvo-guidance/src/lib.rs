//! `quatvo-guidance`: the paper's §4 and Algorithm 1 (to be filled in by the
//! closed-loop issue): the destination task quaternion (eqs. 26–33), the
//! avoidance task quaternion (eqs. 25, 34–38), their composition (eq. 39) in
//! a general task hierarchy, and the avoidance-mode logic of eq. 15. It knows
//! nothing about control laws or files; it never depends on `quatvo-control`.
