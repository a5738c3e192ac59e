//! The recorder: samples of the closed loop at a fixed interval, and their
//! CSV form (a header with units; empty fields where a value does not apply,
//! never NaN).

use glam::{DQuat, DVec3, DVec4};
use std::fmt::Write as _;

/// One recorded sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// Time, s.
    pub t_s: f64,
    /// Position p^n, NED, m.
    pub p_n: DVec3,
    /// Body velocity v^b, m/s.
    pub v_b: DVec3,
    /// Inertial velocity v^n, m/s.
    pub v_n: DVec3,
    /// Attitude q_nb (glam order inside; written scalar first).
    pub q_nb: DQuat,
    /// Body rates ω_nb^b (p, q, r), rad/s.
    pub w_b: DVec3,
    /// Roll, pitch, yaw, rad.
    pub euler_rad: DVec3,
    /// Angle of attack, rad.
    pub alpha_rad: f64,
    /// Sideslip, rad.
    pub beta_rad: f64,
    /// Airspeed, m/s.
    pub speed_m_s: f64,
    /// Applied thrust, N.
    pub thrust_n: f64,
    /// Applied deflections [δa, δe, δr], rad.
    pub surfaces_rad: DVec3,
    /// Which commands were clipped: thrust, aileron, elevator, rudder.
    pub saturated: [bool; 4],
    /// q*_ds = [1, 0] − q_ds, scalar first.
    pub q_star: DVec4,
    /// Attitude error angle, rad.
    pub error_angle_rad: f64,
    /// Rate error s = ω_nb − ω_ref, body frame, rad/s.
    pub rate_error_b: DVec3,
    /// Mode flag Y.
    pub avoiding: bool,
    /// v_avo, n-frame, m/s, while avoiding.
    pub v_avo_n: Option<DVec3>,
    /// Avoidance plane δ, rad, while avoiding.
    pub plane_delta_rad: Option<f64>,
    /// Distance to each obstacle, m.
    pub obstacle_distances_m: Vec<f64>,
}

/// The CSV header, with units, for `n_obstacles` obstacles.
#[must_use]
pub fn csv_header(n_obstacles: usize) -> String {
    let mut h = String::from(
        "t_s,x_n_m,y_n_m,z_n_m,u_b_m_s,v_b_m_s,w_b_m_s,vx_n_m_s,vy_n_m_s,vz_n_m_s,q0,q1,q2,q3,p_rad_s,q_rad_s,r_rad_s,\
roll_deg,pitch_deg,yaw_deg,alpha_deg,beta_deg,speed_m_s,thrust_n,aileron_deg,elevator_deg,rudder_deg,\
sat_thrust,sat_aileron,sat_elevator,sat_rudder,qstar0,qstar1,qstar2,qstar3,error_angle_deg,\
rate_err_p_rad_s,rate_err_q_rad_s,rate_err_r_rad_s,mode_y,v_avo_x_m_s,v_avo_y_m_s,v_avo_z_m_s,plane_delta_deg",
    );
    for i in 0..n_obstacles {
        let _ = write!(h, ",distance_obstacle{i}_m");
    }
    h
}

/// `v` as a CSV field: finite numbers in full precision, anything else empty.
fn field(out: &mut String, v: f64) {
    out.push(',');
    if v.is_finite() {
        let _ = write!(out, "{v}");
    }
}

impl Record {
    /// This sample as one CSV row matching [`csv_header`].
    #[must_use]
    pub fn csv_row(&self) -> String {
        let mut s = String::with_capacity(512);
        let _ = write!(s, "{}", if self.t_s.is_finite() { self.t_s } else { 0.0 });
        let deg = f64::to_degrees;
        let q = self.q_nb;
        let vals = [
            self.p_n.x,
            self.p_n.y,
            self.p_n.z,
            self.v_b.x,
            self.v_b.y,
            self.v_b.z,
            self.v_n.x,
            self.v_n.y,
            self.v_n.z,
            q.w,
            q.x,
            q.y,
            q.z,
            self.w_b.x,
            self.w_b.y,
            self.w_b.z,
            deg(self.euler_rad.x),
            deg(self.euler_rad.y),
            deg(self.euler_rad.z),
            deg(self.alpha_rad),
            deg(self.beta_rad),
            self.speed_m_s,
            self.thrust_n,
            deg(self.surfaces_rad.x),
            deg(self.surfaces_rad.y),
            deg(self.surfaces_rad.z),
        ];
        for v in vals {
            field(&mut s, v);
        }
        for b in self.saturated {
            s.push_str(if b { ",1" } else { ",0" });
        }
        for v in self.q_star.to_array() {
            field(&mut s, v);
        }
        field(&mut s, deg(self.error_angle_rad));
        for v in self.rate_error_b.to_array() {
            field(&mut s, v);
        }
        s.push_str(if self.avoiding { ",1" } else { ",0" });
        match self.v_avo_n {
            Some(v) => v.to_array().iter().for_each(|x| field(&mut s, *x)),
            None => s.push_str(",,,"),
        }
        match self.plane_delta_rad {
            Some(d) => field(&mut s, deg(d)),
            None => s.push(','),
        }
        for d in &self.obstacle_distances_m {
            field(&mut s, *d);
        }
        s
    }
}

/// The whole recording as CSV text.
#[must_use]
pub fn to_csv(records: &[Record], n_obstacles: usize) -> String {
    let mut out = csv_header(n_obstacles);
    out.push('\n');
    for r in records {
        out.push_str(&r.csv_row());
        out.push('\n');
    }
    out
}
