//! WGS-84 geodetic ↔ local NED (the n-frame) through Earth-centred,
//! Earth-fixed (ECEF) coordinates: the formulas of EPSG Guidance Note 7-2
//! (geographic/geocentric conversions, method 9602, and the topocentric
//! rotation), used by the `.daa` reader and writer.
//!
//! Conventions: latitude and longitude in radians inside, height above the
//! ellipsoid in m; the local frame's origin is a geodetic point, its axes
//! north, east, down there.

use glam::{DMat3, DVec3};

/// WGS-84 semi-major axis, m.
pub const WGS84_A_M: f64 = 6_378_137.0;
/// WGS-84 flattening.
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;

fn e2() -> f64 {
    WGS84_F * (2.0 - WGS84_F)
}

/// A geodetic position: latitude and longitude, rad; height, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geodetic {
    /// Latitude φ, rad.
    pub lat_rad: f64,
    /// Longitude λ, rad.
    pub lon_rad: f64,
    /// Height above the ellipsoid, m.
    pub height_m: f64,
}

impl Geodetic {
    /// ECEF position, m: X = (ν + h) cos φ cos λ, Y = (ν + h) cos φ sin λ,
    /// Z = ((1 − e²) ν + h) sin φ, with ν = a / √(1 − e² sin² φ).
    #[must_use]
    pub fn to_ecef(&self) -> DVec3 {
        let (sp, cp) = self.lat_rad.sin_cos();
        let (sl, cl) = self.lon_rad.sin_cos();
        let nu = WGS84_A_M / (1.0 - e2() * sp * sp).sqrt();
        DVec3::new(
            (nu + self.height_m) * cp * cl,
            (nu + self.height_m) * cp * sl,
            ((1.0 - e2()) * nu + self.height_m) * sp,
        )
    }

    /// The geodetic position of an ECEF point (φ by fixed-point iteration,
    /// which converges to 10⁻¹² rad within a few steps near the Earth's
    /// surface).
    #[must_use]
    pub fn from_ecef(x: DVec3) -> Self {
        let lon = x.y.atan2(x.x);
        let p = x.x.hypot(x.y);
        let mut lat = x.z.atan2(p * (1.0 - e2()));
        let mut h = 0.0;
        for _ in 0..20 {
            let sp = lat.sin();
            let nu = WGS84_A_M / (1.0 - e2() * sp * sp).sqrt();
            h = if lat.cos().abs() > 1e-9 {
                p / lat.cos() - nu
            } else {
                x.z.abs() - nu * (1.0 - e2())
            };
            let next = x.z.atan2(p * (1.0 - e2() * nu / (nu + h)));
            let done = (next - lat).abs() < 1e-14;
            lat = next;
            if done {
                break;
            }
        }
        Self {
            lat_rad: lat,
            lon_rad: lon,
            height_m: h,
        }
    }

    /// The rotation taking ECEF vectors into the local NED frame here.
    #[must_use]
    pub fn ned_from_ecef(&self) -> DMat3 {
        let (sp, cp) = self.lat_rad.sin_cos();
        let (sl, cl) = self.lon_rad.sin_cos();
        // Rows: north, east, down.
        DMat3::from_cols(
            DVec3::new(-sp * cl, -sl, -cp * cl),
            DVec3::new(-sp * sl, cl, -cp * sl),
            DVec3::new(cp, 0.0, -sp),
        )
    }
}

/// A local NED frame at a geodetic origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalNed {
    origin: Geodetic,
    origin_ecef: DVec3,
    ned_from_ecef: DMat3,
}

impl LocalNed {
    /// The frame at `origin`.
    #[must_use]
    pub fn new(origin: Geodetic) -> Self {
        Self {
            origin,
            origin_ecef: origin.to_ecef(),
            ned_from_ecef: origin.ned_from_ecef(),
        }
    }

    /// Its origin.
    #[must_use]
    pub fn origin(&self) -> Geodetic {
        self.origin
    }

    /// A geodetic point in this frame, m.
    #[must_use]
    pub fn to_ned(&self, g: &Geodetic) -> DVec3 {
        self.ned_from_ecef * (g.to_ecef() - self.origin_ecef)
    }

    /// A local-NED point of this frame as a geodetic position.
    #[must_use]
    pub fn to_geodetic(&self, p_n: DVec3) -> Geodetic {
        Geodetic::from_ecef(self.origin_ecef + self.ned_from_ecef.transpose() * p_n)
    }

    /// A velocity given in the local NED frame at `at` (north, east, down,
    /// m/s), in this frame.
    #[must_use]
    pub fn velocity_to_ned(&self, at: &Geodetic, v_local: DVec3) -> DVec3 {
        self.ned_from_ecef * (at.ned_from_ecef().transpose() * v_local)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dms(d: f64, m: f64, s: f64) -> f64 {
        (d + m / 60.0 + s / 3600.0).to_radians()
    }

    /// EPSG Guidance Note 7-2, geographic/geocentric example (WGS 84):
    /// 53°48'33.820"N, 2°07'46.380"E, 73.000 m is X = 3 771 793.97 m,
    /// Y = 140 253.34 m, Z = 5 124 304.35 m.
    #[test]
    fn epsg_7_2_geographic_to_geocentric_example() {
        let g = Geodetic {
            lat_rad: dms(53.0, 48.0, 33.82),
            lon_rad: dms(2.0, 7.0, 46.38),
            height_m: 73.0,
        };
        let x = g.to_ecef();
        let published = DVec3::new(3_771_793.97, 140_253.34, 5_124_304.35);
        assert!((x - published).abs().max_element() < 0.006, "{x}");
        let back = Geodetic::from_ecef(published);
        assert!((back.lat_rad - g.lat_rad).abs() < 1e-9);
        assert!((back.lon_rad - g.lon_rad).abs() < 1e-9);
        assert!((back.height_m - 73.0).abs() < 0.01);
    }

    /// One arc-second of latitude is about 30.9 m at 45°, and a point
    /// straight up is straight up (−d).
    #[test]
    fn local_ned_axes_point_north_east_down() {
        let o = Geodetic {
            lat_rad: 45f64.to_radians(),
            lon_rad: 7f64.to_radians(),
            height_m: 0.0,
        };
        let f = LocalNed::new(o);
        let up = f.to_ned(&Geodetic {
            height_m: 100.0,
            ..o
        });
        assert!((up - DVec3::new(0.0, 0.0, -100.0)).length() < 1e-6);
        let north = f.to_ned(&Geodetic {
            lat_rad: o.lat_rad + (1.0f64 / 3600.0).to_radians(),
            ..o
        });
        assert!(
            (north.x - 30.87).abs() < 0.05 && north.y.abs() < 1e-6,
            "{north}"
        );
        let p = DVec3::new(1234.5, -987.6, -250.0);
        assert!((f.to_ned(&f.to_geodetic(p)) - p).length() < 1e-6);
    }
}
