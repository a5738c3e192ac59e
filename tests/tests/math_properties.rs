//! Property tests of `quatvo-math` (proptest). Each property is a law of
//! quaternion algebra or of the definitions in §2.1 of the paper.

use glam::{DMat3, DQuat, DVec3, DVec4};
use proptest::prelude::*;
use quatvo_math::{
    product_matrix, product_matrix_as_printed, quat_to_scalar_first, rotation_angle,
    rotation_matrix_eq1, shortest_arc, skew, skew_pinv,
};

fn vec3(range: f64) -> impl Strategy<Value = DVec3> {
    (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

fn unit_quat() -> impl Strategy<Value = DQuat> {
    (vec3(1.0), -1.0..1.0f64)
        .prop_filter("non-degenerate", |(v, w)| v.length_squared() + w * w > 1e-3)
        .prop_map(|(v, w)| DQuat::from_xyzw(v.x, v.y, v.z, w).normalize())
}

fn as_vec4(q: DQuat) -> DVec4 {
    DVec4::from_array(quat_to_scalar_first(q))
}

fn mat_close(a: DMat3, b: DMat3, tol: f64) -> bool {
    (a - b).to_cols_array().iter().all(|x| x.abs() <= tol)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn eq1_is_orthonormal_with_det_one(q in unit_quat()) {
        let r = rotation_matrix_eq1(q);
        prop_assert!(mat_close(r.transpose() * r, DMat3::IDENTITY, 1e-13));
        prop_assert!((r.determinant() - 1.0).abs() < 1e-13);
        prop_assert!(mat_close(r, DMat3::from_quat(q), 1e-14));
    }

    #[test]
    fn eq1_is_a_homomorphism(q in unit_quat(), p in unit_quat()) {
        let lhs = rotation_matrix_eq1(q * p);
        let rhs = rotation_matrix_eq1(q) * rotation_matrix_eq1(p);
        prop_assert!(mat_close(lhs, rhs, 1e-13));
    }

    #[test]
    fn product_matrix_is_the_hamilton_product(q in unit_quat(), p in unit_quat()) {
        let got = product_matrix(q) * as_vec4(p);
        prop_assert!((got - as_vec4(q * p)).length() < 1e-14);
        // As printed in §2.1, M(q)p is p ⊗ q (see docs/deviations.md).
        let printed = product_matrix_as_printed(q) * as_vec4(p);
        prop_assert!((printed - as_vec4(p * q)).length() < 1e-14);
    }

    #[test]
    fn shortest_arc_maps_a_onto_b_with_minimal_angle(a in vec3(10.0), b in vec3(10.0)) {
        prop_assume!(a.length() > 1e-6 && b.length() > 1e-6);
        let q = shortest_arc(a, b, DVec3::Z).unwrap();
        prop_assert!((q.length() - 1.0).abs() < 1e-14);
        prop_assert!((q * a.normalize() - b.normalize()).length() < 1e-12);
        // The angle equals the angle between a and b: no smaller rotation
        // can map a onto b.
        let between = a.normalize().dot(b.normalize()).clamp(-1.0, 1.0).acos();
        let cross = a.normalize().cross(b.normalize()).length();
        let tol = if cross > 1e-6 { 1e-12 } else { 1e-6 };
        prop_assert!((rotation_angle(q) - between).abs() < tol);
    }

    #[test]
    fn shortest_arc_near_anti_parallel(a in vec3(1.0), tilt in vec3(1e-7)) {
        prop_assume!(a.length() > 1e-3);
        let b = -a + tilt;
        let q = shortest_arc(a, b, DVec3::Z).unwrap();
        prop_assert!((q * a.normalize() - b.normalize()).length() < 1e-12);
    }

    #[test]
    fn skew_is_cross(a in vec3(100.0), b in vec3(100.0)) {
        prop_assert!((skew(a) * b - a.cross(b)).length() <= 1e-12 * (1.0 + a.length() * b.length()));
    }

    #[test]
    fn skew_pinv_projects_orthogonally(a in vec3(100.0), b in vec3(100.0)) {
        prop_assume!(a.length() > 1e-3);
        let got = skew_pinv(a) * (skew(a) * b);
        let want = b - a * (a.dot(b) / a.length_squared());
        prop_assert!((got - want).length() <= 1e-9 * (1.0 + b.length()));
    }

    /// Theorem 1 (the composite angle does not depend on the order) holds
    /// for any Hamilton product, so it cannot test our code; what it needs
    /// from us is a correct `rotation_angle`. Oracle: the trace of glam's
    /// rotation matrix, θ = acos((tr R − 1)/2), for both orders.
    #[test]
    fn rotation_angle_matches_the_trace_of_the_rotation_matrix(q in unit_quat(), p in unit_quat()) {
        for c in [q * p, p * q] {
            let r = glam::DMat3::from_quat(c);
            let trace = r.x_axis.x + r.y_axis.y + r.z_axis.z;
            let want = ((trace - 1.0) / 2.0).clamp(-1.0, 1.0).acos();
            // acos loses digits near 0 and π; compare through cos.
            prop_assert!((rotation_angle(c).cos() - want.cos()).abs() < 1e-12);
        }
    }
}
