//! The recorder's samples of the closed loop at a fixed interval, and their
//! row layout: the header with units and each row's fields ([`Cell`]s,
//! empty where a value does not apply, never NaN). `quatvo-io` writes them
//! as CSV, the Python package as arrays.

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
    /// The wind at the UAV (steady plus gusts), n-frame, m/s.
    pub wind_n: DVec3,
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
    /// Distance to each other UAV, in file order, m (`None` once that UAV
    /// has arrived and left).
    pub uav_distances_m: Vec<Option<f64>>,
}

/// The CSV header, with units, for `n_obstacles` obstacles.
#[must_use]
pub fn csv_header(n_obstacles: usize) -> String {
    csv_header_with_uavs(n_obstacles, &[])
}

/// The CSV header for `n_obstacles` obstacles and the other UAVs named
/// `other_uavs` (a `distance_<name>_m` column each).
#[must_use]
pub fn csv_header_with_uavs(n_obstacles: usize, other_uavs: &[&str]) -> String {
    let mut h = String::from(
        "t_s,x_n_m,y_n_m,z_n_m,u_b_m_s,v_b_m_s,w_b_m_s,vx_n_m_s,vy_n_m_s,vz_n_m_s,q0,q1,q2,q3,p_rad_s,q_rad_s,r_rad_s,\
roll_deg,pitch_deg,yaw_deg,alpha_deg,beta_deg,speed_m_s,thrust_n,aileron_deg,elevator_deg,rudder_deg,\
sat_thrust,sat_aileron,sat_elevator,sat_rudder,qstar0,qstar1,qstar2,qstar3,error_angle_deg,\
rate_err_p_rad_s,rate_err_q_rad_s,rate_err_r_rad_s,mode_y,v_avo_x_m_s,v_avo_y_m_s,v_avo_z_m_s,plane_delta_deg,\
wind_x_n_m_s,wind_y_n_m_s,wind_z_n_m_s,ground_speed_m_s",
    );
    for i in 0..n_obstacles {
        let _ = write!(h, ",distance_obstacle{i}_m");
    }
    for name in other_uavs {
        let _ = write!(h, ",distance_{name}_m");
    }
    h
}

/// A finite number, or nothing (an empty CSV field, never NaN).
fn fin(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// One field of a row: a number (`None` where it does not apply or is not
/// finite, never NaN) or a 0/1 flag.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Cell {
    /// A number, in the unit its column's name gives.
    Number(Option<f64>),
    /// A flag.
    Flag(bool),
}

impl Record {
    /// The row's fields in [`csv_header_with_uavs`]'s order, appended to
    /// `out`: numbers in full precision, angles in degrees as the header
    /// says. The CSV writer and the Python package both read rows this way.
    pub fn cells(&self, out: &mut Vec<Cell>) {
        let deg = f64::to_degrees;
        let num = |v: f64| Cell::Number(fin(v));
        let q = self.q_nb;
        let head = [
            self.t_s,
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
        out.extend(head.map(num));
        out.extend(self.saturated.map(Cell::Flag));
        let tail = [
            self.q_star.x,
            self.q_star.y,
            self.q_star.z,
            self.q_star.w,
            deg(self.error_angle_rad),
            self.rate_error_b.x,
            self.rate_error_b.y,
            self.rate_error_b.z,
        ];
        out.extend(tail.map(num));
        out.push(Cell::Flag(self.avoiding));
        let v_avo = self.v_avo_n.map(|v| v.to_array());
        out.extend((0..3).map(|i| Cell::Number(v_avo.and_then(|v| fin(v[i])))));
        out.push(Cell::Number(self.plane_delta_rad.and_then(|d| fin(deg(d)))));
        let air = [
            self.wind_n.x,
            self.wind_n.y,
            self.wind_n.z,
            self.v_n.length(),
        ];
        out.extend(air.map(num));
        out.extend(self.obstacle_distances_m.iter().map(|d| num(*d)));
        out.extend(
            self.uav_distances_m
                .iter()
                .map(|d| Cell::Number(d.and_then(fin))),
        );
    }
}

impl serde::Serialize for Record {
    /// One CSV row matching [`csv_header`] ([`Record::cells`]): flags as
    /// 0/1, and an empty field where a number does not apply.
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeTuple;
        let mut cells = Vec::with_capacity(64);
        self.cells(&mut cells);
        let mut t = ser.serialize_tuple(cells.len())?;
        for c in cells {
            match c {
                Cell::Number(v) => t.serialize_element(&v)?,
                Cell::Flag(b) => t.serialize_element(&u8::from(b))?,
            }
        }
        t.end()
    }
}
