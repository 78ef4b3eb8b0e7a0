//! The WGS-84 geodetic frame, Earth-centred Earth-fixed (ECEF) coordinates and the local
//! east-north-up (ENU) frame of a planning scenario.
//!
//! # Heights
//! A [`Geodetic`] altitude is the height above the WGS-84 ellipsoid. Scenario files and SRTM
//! tiles give heights above mean sea level (the EGM96 geoid for SRTM); this crate uses those
//! values *as* ellipsoidal heights. Every height in a mission (origin, SRTM terrain, exported
//! waypoints) goes through the same convention, so the local geometry is right up to the
//! geoid's slope over the planning area (well below a metre over tens of kilometres), and an
//! altitude written to a mission file means "above mean sea level" again. Only the absolute
//! offset between the ellipsoid and the geoid (tens of metres) is dropped, on purpose.
//!
//! # Formulas
//! With semi-major axis `a`, flattening `f`, `e^2 = f (2 - f)` and the prime-vertical radius
//! `N(phi) = a / sqrt(1 - e^2 sin^2 phi)`, the forward map is exact and closed-form:
//!
//! ```text
//! X = (N + h) cos phi cos lambda
//! Y = (N + h) cos phi sin lambda
//! Z = (N (1 - e^2) + h) sin phi
//! ```
//!
//! The inverse ([`ecef_to_geodetic`]) iterates the fixed point
//! `phi = atan2(Z + e^2 N(phi) sin phi, p)` with `p = sqrt(X^2 + Y^2)`, starting from
//! `atan2(Z, p (1 - e^2))`; each step shrinks the error by a factor of about `e^2 = 0.0067`,
//! and it stops when `phi` changes by less than `1e-14` rad (at most 32 steps, in practice 5
//! to 7 near the Earth's surface). The height is then `h = p cos phi + Z sin phi - a^2 / N`,
//! which is well conditioned at the poles and at the equator alike.
//!
//! The ENU frame about an origin `(phi0, lambda0, h0)` with ECEF position `r0` is
//! `enu = R (r - r0)`, the rows of `R` being the unit vectors east
//! `(-sin lambda0, cos lambda0, 0)`, north `(-sin phi0 cos lambda0, -sin phi0 sin lambda0,
//! cos phi0)` and up `(cos phi0 cos lambda0, cos phi0 sin lambda0, sin phi0)`; the inverse is
//! `r = r0 + R^T enu`. The local frame is a plane tangent to the ellipsoid at the origin, so
//! a local point with `z = 0` far from the origin lies above the ellipsoid (by about
//! `d^2 / 2R`, 8 cm at 1 km).

use nalgebra::{Matrix3, Vector3};

use crate::error::{MissionError, finite, finite_vec};

/// WGS-84 semi-major axis `a` (m).
pub const WGS84_A: f64 = 6_378_137.0;
/// WGS-84 flattening `f`.
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;
/// WGS-84 first eccentricity squared, `e^2 = f (2 - f)`.
pub const WGS84_E2: f64 = WGS84_F * (2.0 - WGS84_F);

/// A WGS-84 geodetic position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geodetic {
    /// Latitude (degrees, north positive), in `[-90, 90]`.
    pub lat_deg: f64,
    /// Longitude (degrees, east positive), in `[-180, 180]`.
    pub lon_deg: f64,
    /// Height (m); see the module documentation for the mean-sea-level convention.
    pub alt_m: f64,
}

impl Geodetic {
    /// A validated geodetic position.
    ///
    /// # Errors
    /// [`MissionError::NonFinite`] for a non-finite value, [`MissionError::OutOfRange`] for a
    /// latitude outside `[-90, 90]` or a longitude outside `[-180, 180]`.
    pub fn new(lat_deg: f64, lon_deg: f64, alt_m: f64) -> Result<Self, MissionError> {
        let g = Self {
            lat_deg,
            lon_deg,
            alt_m,
        };
        g.validate()?;
        Ok(g)
    }

    /// Checks the ranges listed on the fields.
    ///
    /// # Errors
    /// As [`Geodetic::new`].
    pub fn validate(&self) -> Result<(), MissionError> {
        finite("latitude", self.lat_deg)?;
        finite("longitude", self.lon_deg)?;
        finite("altitude", self.alt_m)?;
        if !(-90.0..=90.0).contains(&self.lat_deg) {
            return Err(MissionError::OutOfRange {
                what: "latitude",
                value: self.lat_deg,
                range: "[-90, 90] degrees",
            });
        }
        if !(-180.0..=180.0).contains(&self.lon_deg) {
            return Err(MissionError::OutOfRange {
                what: "longitude",
                value: self.lon_deg,
                range: "[-180, 180] degrees",
            });
        }
        Ok(())
    }
}

/// The prime-vertical radius of curvature `N(phi) = a / sqrt(1 - e^2 sin^2 phi)` (m) at
/// geodetic latitude `phi` (radians).
pub fn prime_vertical_radius(lat_rad: f64) -> f64 {
    let s = lat_rad.sin();
    WGS84_A / (1.0 - WGS84_E2 * s * s).sqrt()
}

/// The ECEF position (m) of a geodetic position: the closed-form formulas of the module
/// documentation. The input is not validated (use [`Geodetic::new`]).
pub fn geodetic_to_ecef(g: &Geodetic) -> Vector3<f64> {
    let (phi, lam) = (g.lat_deg.to_radians(), g.lon_deg.to_radians());
    let n = prime_vertical_radius(phi);
    let (sp, cp) = phi.sin_cos();
    let (sl, cl) = lam.sin_cos();
    Vector3::new(
        (n + g.alt_m) * cp * cl,
        (n + g.alt_m) * cp * sl,
        (n * (1.0 - WGS84_E2) + g.alt_m) * sp,
    )
}

/// The geodetic position of an ECEF point (m), by the fixed-point iteration of the module
/// documentation (latitude to about `1e-14` rad for points within a few hundred kilometres
/// of the surface). The longitude is `atan2(Y, X)`, 0 on the polar axis.
///
/// # Errors
/// [`MissionError::NonFinite`] for a non-finite coordinate; [`MissionError::OutOfRange`] for
/// a point within 1 km of the Earth's centre, where geodetic coordinates are meaningless.
pub fn ecef_to_geodetic(r: &Vector3<f64>) -> Result<Geodetic, MissionError> {
    finite_vec("ECEF point", r)?;
    let norm = r.norm();
    if norm < 1000.0 {
        return Err(MissionError::OutOfRange {
            what: "distance of the ECEF point from the Earth's centre (m)",
            value: norm,
            range: ">= 1000 m",
        });
    }
    let p = r.x.hypot(r.y);
    let lam = r.y.atan2(r.x);
    let mut phi = r.z.atan2(p * (1.0 - WGS84_E2));
    for _ in 0..32 {
        let n = prime_vertical_radius(phi);
        let next = (r.z + WGS84_E2 * n * phi.sin()).atan2(p);
        let done = (next - phi).abs() < 1e-14;
        phi = next;
        if done {
            break;
        }
    }
    let n = prime_vertical_radius(phi);
    let (sp, cp) = phi.sin_cos();
    // a^2 / N = N (1 - e^2 sin^2 phi).
    let h = p * cp + r.z * sp - n * (1.0 - WGS84_E2 * sp * sp);
    Ok(Geodetic {
        lat_deg: phi.to_degrees(),
        lon_deg: lam.to_degrees(),
        alt_m: h,
    })
}

/// A local east-north-up frame (x east, y north, z up; m) about a geodetic origin: the frame
/// of the planning scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    origin: Geodetic,
    origin_ecef: Vector3<f64>,
    /// ECEF to ENU rotation (rows east, north, up).
    rot: Matrix3<f64>,
}

impl LocalFrame {
    /// The ENU frame about `origin` (the scenario's `[geo] origin`, local point `(0, 0, 0)`).
    ///
    /// # Errors
    /// As [`Geodetic::new`] for an invalid origin.
    pub fn new(origin: Geodetic) -> Result<Self, MissionError> {
        origin.validate()?;
        let (sp, cp) = origin.lat_deg.to_radians().sin_cos();
        let (sl, cl) = origin.lon_deg.to_radians().sin_cos();
        let rot = Matrix3::new(-sl, cl, 0.0, -sp * cl, -sp * sl, cp, cp * cl, cp * sl, sp);
        Ok(Self {
            origin,
            origin_ecef: geodetic_to_ecef(&origin),
            rot,
        })
    }

    /// The geodetic origin.
    pub fn origin(&self) -> Geodetic {
        self.origin
    }

    /// The ECEF point of a local ENU point: `r = r0 + R^T enu`.
    ///
    /// # Errors
    /// [`MissionError::NonFinite`] for a non-finite coordinate.
    pub fn local_to_ecef(&self, p: &Vector3<f64>) -> Result<Vector3<f64>, MissionError> {
        finite_vec("local point", p)?;
        Ok(self.origin_ecef + self.rot.transpose() * p)
    }

    /// The local ENU point of an ECEF point: `enu = R (r - r0)`.
    ///
    /// # Errors
    /// [`MissionError::NonFinite`] for a non-finite coordinate.
    pub fn ecef_to_local(&self, r: &Vector3<f64>) -> Result<Vector3<f64>, MissionError> {
        finite_vec("ECEF point", r)?;
        Ok(self.rot * (r - self.origin_ecef))
    }

    /// The geodetic position of a local ENU point.
    ///
    /// # Errors
    /// [`MissionError::NonFinite`] for a non-finite coordinate, and as
    /// [`ecef_to_geodetic`].
    pub fn to_geodetic(&self, p: &Vector3<f64>) -> Result<Geodetic, MissionError> {
        ecef_to_geodetic(&self.local_to_ecef(p)?)
    }

    /// The local ENU point of a geodetic position.
    ///
    /// # Errors
    /// As [`Geodetic::validate`].
    pub fn to_local(&self, g: &Geodetic) -> Result<Vector3<f64>, MissionError> {
        g.validate()?;
        self.ecef_to_local(&geodetic_to_ecef(g))
    }
}
