//! A mission: a home position and a list of MAVLink mission items (take-off, waypoints,
//! land), the model both file writers share.
//!
//! # From waypoints to items
//! [`Mission::from_local`] turns simplified waypoints `w_0 .. w_m` (local ENU, m; `w_0` the
//! plan's start, `w_m` its target) into:
//!
//! * the home position: the launch point `(w_0.x, w_0.y, home_z)`, `home_z` being
//!   [`MissionSettings::home_z`] or, by default, `w_0.z` (the plan starts on the ground, as
//!   in the paper). The autopilot sets its real home when it arms; frame-3 altitudes are
//!   relative to it, so `home_z` must be the ground at the start when the plan starts in the
//!   air;
//! * `MAV_CMD_NAV_TAKEOFF` (22) at `w_0`'s latitude and longitude, a vertical climb. When
//!   `w_0` lies at least [`MIN_TAKEOFF_ALTITUDE`] above home (a start in the air), it climbs
//!   to `w_0`'s altitude. Otherwise the plan leaves the ground at `w_0`, and the climb goes to
//!   [`MissionSettings::takeoff_altitude`] above home, by default the altitude of `w_1` (at
//!   least [`MIN_TAKEOFF_ALTITUDE`]); the vehicle then flies straight from the top of the
//!   climb to `w_1`. Autopilots may enforce a minimum take-off altitude of their own;
//! * `MAV_CMD_NAV_WAYPOINT` (16) at each of `w_1 .. w_m`, except that `w_1` is dropped when it
//!   lies within [`MissionSettings::merge_distance`] of the top of the climb and is not the
//!   last waypoint (the climb already reaches it);
//! * `MAV_CMD_NAV_LAND` (21) at `w_m`'s latitude and longitude, altitude 0 above home
//!   (PX4 and ArduPilot descend to the ground there; the altitude is not used).
//!
//! Every item uses frame 3, `MAV_FRAME_GLOBAL_RELATIVE_ALT`: latitude and longitude in
//! degrees, altitude in metres above home. Params 1–3 are 0 (no hold time, the autopilot's
//! default acceptance radius, no pass radius). Param 4, the yaw, is unset by default (NaN,
//! `null` in a `.plan` file: the autopilot's own heading, as QGroundControl writes it; a 0
//! would turn a PX4 multicopter north); [`Yaw::FollowLeg`] sets it to the heading of the leg
//! the item begins. Set [`MissionItem::params`] to change any of them.

use nalgebra::Vector3;

use crate::error::{MissionError, finite, finite_vec, non_negative, positive};
use crate::geo::{Geodetic, LocalFrame};

/// The smallest altitude (m above home) at which a start counts as "in the air".
pub const MIN_TAKEOFF_ALTITUDE: f64 = 0.5;

/// What param 4 (yaw) of the take-off and waypoint items says.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Yaw {
    /// Unset (NaN): the autopilot keeps its own heading policy.
    #[default]
    Unset,
    /// The heading (degrees clockwise from north, in `[0, 360)`) of the horizontal leg from
    /// the item to the next position; unset where that leg is vertical (shorter than 1 mm
    /// horizontally). The land item keeps the yaw unset.
    FollowLeg,
}

/// The MAVLink commands a mission of this crate uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Command {
    /// `MAV_CMD_NAV_WAYPOINT` = 16.
    Waypoint,
    /// `MAV_CMD_NAV_LAND` = 21.
    Land,
    /// `MAV_CMD_NAV_TAKEOFF` = 22.
    Takeoff,
}

impl Command {
    /// The MAVLink `MAV_CMD` number.
    pub fn code(self) -> u16 {
        match self {
            Command::Waypoint => 16,
            Command::Land => 21,
            Command::Takeoff => 22,
        }
    }

    /// The command of a `MAV_CMD` number, if it is one of the three.
    pub fn from_code(code: i64) -> Option<Self> {
        match code {
            16 => Some(Command::Waypoint),
            21 => Some(Command::Land),
            22 => Some(Command::Takeoff),
            _ => None,
        }
    }
}

/// The heading (degrees clockwise from north, in `[0, 360)`) of the horizontal leg from
/// `from` to `to` (local ENU, m), or `None` for a leg shorter than 1 mm horizontally.
pub fn heading_deg(from: &Vector3<f64>, to: &Vector3<f64>) -> Option<f64> {
    let d = to - from;
    if d.xy().norm() < 1e-3 {
        return None;
    }
    // atan2(east, north): 0 north, 90 east.
    let h = d.x.atan2(d.y).to_degrees().rem_euclid(360.0);
    // rem_euclid of a tiny negative angle rounds to 360: that is north.
    Some(if h >= 360.0 { 0.0 } else { h })
}

/// `MAV_FRAME_GLOBAL` = 0: altitude above mean sea level (the WPL home row).
pub const FRAME_GLOBAL: u8 = 0;
/// `MAV_FRAME_GLOBAL_RELATIVE_ALT` = 3: altitude relative to home (every mission item).
pub const FRAME_GLOBAL_RELATIVE_ALT: u8 = 3;

/// One mission item, in frame 3 (altitude relative to home).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionItem {
    /// What the vehicle does.
    pub command: Command,
    /// MAVLink params 1–4 of the command; `None` is "unset" (NaN in MAVLink, `null` in a
    /// `.plan` file, `nan` in a WPL file: the autopilot's default).
    pub params: [Option<f64>; 4],
    /// Latitude (degrees), MAVLink param 5.
    pub lat_deg: f64,
    /// Longitude (degrees), MAVLink param 6.
    pub lon_deg: f64,
    /// Altitude above home (m), MAVLink param 7.
    pub rel_alt_m: f64,
    /// Whether the vehicle continues to the next item on its own.
    pub auto_continue: bool,
}

impl MissionItem {
    /// An item with params 1–3 set to 0, the yaw (param 4) unset and `auto_continue` on.
    pub fn new(command: Command, lat_deg: f64, lon_deg: f64, rel_alt_m: f64) -> Self {
        Self {
            command,
            params: [Some(0.0), Some(0.0), Some(0.0), None],
            lat_deg,
            lon_deg,
            rel_alt_m,
            auto_continue: true,
        }
    }

    /// The item's geodetic position given the home position.
    ///
    /// # Errors
    /// As [`Geodetic::new`].
    pub fn position(&self, home: &Geodetic) -> Result<Geodetic, MissionError> {
        Geodetic::new(self.lat_deg, self.lon_deg, home.alt_m + self.rel_alt_m)
    }

    fn validate(&self) -> Result<(), MissionError> {
        Geodetic::new(self.lat_deg, self.lon_deg, self.rel_alt_m)?;
        for p in self.params.iter().flatten() {
            finite("mission item param", *p)?;
        }
        Ok(())
    }
}

/// Vehicle and speed information written into a `.plan` file, and the launch height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionSettings {
    /// MAVLink `MAV_AUTOPILOT` of the target firmware; default 12 (PX4). 3 is ArduPilot,
    /// 0 generic.
    pub firmware_type: u32,
    /// MAVLink `MAV_TYPE` of the vehicle; default 2 (quadrotor).
    pub vehicle_type: u32,
    /// Cruise speed (m/s) for fixed-wing planning in QGroundControl, `> 0`; default 15.
    pub cruise_speed: f64,
    /// Hover speed (m/s) of a multicopter, `> 0`; default 5.
    pub hover_speed: f64,
    /// Local z (m) of the launch point below the start; default `None`, the start's own z.
    pub home_z: Option<f64>,
    /// Take-off climb (m above home) for a start on the ground, `>=`
    /// [`MIN_TAKEOFF_ALTITUDE`]; default `None`: the first waypoint's altitude above home
    /// (at least [`MIN_TAKEOFF_ALTITUDE`]).
    pub takeoff_altitude: Option<f64>,
    /// A first waypoint within this distance (m, `>= 0`) of the top of the take-off climb is
    /// dropped; default 1 m.
    pub merge_distance: f64,
    /// Param 4 of the take-off and waypoint items; default [`Yaw::Unset`].
    pub yaw: Yaw,
}

impl Default for MissionSettings {
    fn default() -> Self {
        Self {
            firmware_type: 12,
            vehicle_type: 2,
            cruise_speed: 15.0,
            hover_speed: 5.0,
            home_z: None,
            takeoff_altitude: None,
            merge_distance: 1.0,
            yaw: Yaw::Unset,
        }
    }
}

impl MissionSettings {
    /// Checks the invariants listed on the fields.
    ///
    /// # Errors
    /// [`MissionError`] for a non-finite or non-positive speed, a non-finite `home_z` or a
    /// `takeoff_altitude` below [`MIN_TAKEOFF_ALTITUDE`], a negative `merge_distance`.
    pub fn validate(&self) -> Result<(), MissionError> {
        positive("cruise_speed", self.cruise_speed)?;
        positive("hover_speed", self.hover_speed)?;
        if let Some(z) = self.home_z {
            finite("home_z", z)?;
        }
        if let Some(t) = self.takeoff_altitude {
            finite("takeoff_altitude", t)?;
            if t < MIN_TAKEOFF_ALTITUDE {
                return Err(MissionError::OutOfRange {
                    what: "takeoff_altitude",
                    value: t,
                    range: ">= MIN_TAKEOFF_ALTITUDE (0.5 m)",
                });
            }
        }
        non_negative("merge_distance", self.merge_distance)?;
        Ok(())
    }
}

/// A mission: home, items and the vehicle information of the `.plan` format.
#[derive(Debug, Clone, PartialEq)]
pub struct Mission {
    /// The planned home position (altitude above mean sea level, m).
    pub home: Geodetic,
    /// The items in flight order.
    pub items: Vec<MissionItem>,
    /// `MAV_AUTOPILOT` of the firmware.
    pub firmware_type: u32,
    /// `MAV_TYPE` of the vehicle.
    pub vehicle_type: u32,
    /// Cruise speed (m/s).
    pub cruise_speed: f64,
    /// Hover speed (m/s).
    pub hover_speed: f64,
}

impl Mission {
    /// The mission flying `waypoints` (local ENU, m), as described in the module
    /// documentation.
    ///
    /// # Errors
    /// [`MissionError::TooFewPoints`] for fewer than 2 waypoints, [`MissionError::NonFinite`]
    /// for a non-finite point, [`MissionError::OutOfRange`] for a start below `home_z`, and
    /// the errors of [`MissionSettings::validate`].
    pub fn from_local(
        frame: &LocalFrame,
        waypoints: &[Vector3<f64>],
        settings: &MissionSettings,
    ) -> Result<Self, MissionError> {
        settings.validate()?;
        if waypoints.len() < 2 {
            return Err(MissionError::TooFewPoints {
                what: "a mission",
                needed: 2,
                got: waypoints.len(),
            });
        }
        for w in waypoints {
            finite_vec("waypoint", w)?;
        }
        let w0 = waypoints[0];
        let home_z = settings.home_z.unwrap_or(w0.z);
        if w0.z < home_z {
            return Err(MissionError::OutOfRange {
                what: "start altitude above home_z (m)",
                value: w0.z - home_z,
                range: ">= 0",
            });
        }
        let home = frame.to_geodetic(&Vector3::new(w0.x, w0.y, home_z))?;
        let geo: Vec<Geodetic> = waypoints
            .iter()
            .map(|w| frame.to_geodetic(w))
            .collect::<Result<_, _>>()?;
        let rel = |g: &Geodetic| g.alt_m - home.alt_m;
        let start_rel = rel(&geo[0]);
        let takeoff_alt = if start_rel >= MIN_TAKEOFF_ALTITUDE {
            start_rel
        } else {
            settings
                .takeoff_altitude
                .unwrap_or_else(|| rel(&geo[1]).max(MIN_TAKEOFF_ALTITUDE))
        };
        let top = frame.to_local(&Geodetic::new(
            geo[0].lat_deg,
            geo[0].lon_deg,
            home.alt_m + takeoff_alt,
        )?)?;
        // The local positions flown after the climb, and their geodetic positions.
        let mut rest: Vec<(Vector3<f64>, Geodetic)> = waypoints[1..]
            .iter()
            .copied()
            .zip(geo[1..].iter().copied())
            .collect();
        if rest.len() > 1 && (rest[0].0 - top).norm() <= settings.merge_distance {
            rest.remove(0);
        }
        let yaw = |from: &Vector3<f64>, to: Option<&Vector3<f64>>| match (settings.yaw, to) {
            (Yaw::FollowLeg, Some(to)) => heading_deg(from, to),
            _ => None,
        };
        let mut items = Vec::with_capacity(rest.len() + 2);
        let mut takeoff = MissionItem::new(
            Command::Takeoff,
            geo[0].lat_deg,
            geo[0].lon_deg,
            takeoff_alt,
        );
        takeoff.params[3] = yaw(&top, rest.first().map(|r| &r.0));
        items.push(takeoff);
        for (k, (w, g)) in rest.iter().enumerate() {
            let mut item = MissionItem::new(Command::Waypoint, g.lat_deg, g.lon_deg, rel(g));
            item.params[3] = yaw(w, rest.get(k + 1).map(|r| &r.0));
            items.push(item);
        }
        let last = geo[geo.len() - 1];
        let mut land = MissionItem::new(Command::Land, last.lat_deg, last.lon_deg, 0.0);
        land.params[3] = None;
        items.push(land);
        Ok(Self {
            home,
            items,
            firmware_type: settings.firmware_type,
            vehicle_type: settings.vehicle_type,
            cruise_speed: settings.cruise_speed,
            hover_speed: settings.hover_speed,
        })
    }

    /// Checks every position, param and speed.
    ///
    /// # Errors
    /// [`MissionError`] for a non-finite value or a latitude/longitude out of range, and
    /// [`MissionError::TooFewPoints`] for a mission without items.
    pub fn validate(&self) -> Result<(), MissionError> {
        self.home.validate()?;
        if self.items.is_empty() {
            return Err(MissionError::TooFewPoints {
                what: "a mission",
                needed: 1,
                got: 0,
            });
        }
        for item in &self.items {
            item.validate()?;
        }
        positive("cruise_speed", self.cruise_speed)?;
        positive("hover_speed", self.hover_speed)?;
        Ok(())
    }

    /// The local positions (m) of the waypoint items (command 16) in order: for a mission
    /// made by [`Mission::from_local`], `w_1 .. w_m` (without `w_1` when it was merged into
    /// the take-off).
    ///
    /// # Errors
    /// As [`LocalFrame::to_local`].
    pub fn waypoints_local(&self, frame: &LocalFrame) -> Result<Vec<Vector3<f64>>, MissionError> {
        self.items
            .iter()
            .filter(|i| i.command == Command::Waypoint)
            .map(|i| frame.to_local(&i.position(&self.home)?))
            .collect()
    }

    /// The path the vehicle flies, in local coordinates (m): home, the top of the take-off
    /// climb, each waypoint, then the land point on the home altitude. Check its segments
    /// against the field to see the take-off and landing legs as flown.
    ///
    /// # Errors
    /// As [`LocalFrame::to_local`].
    pub fn flown_path_local(&self, frame: &LocalFrame) -> Result<Vec<Vector3<f64>>, MissionError> {
        let mut out = Vec::with_capacity(self.items.len() + 1);
        out.push(frame.to_local(&self.home)?);
        for item in &self.items {
            out.push(frame.to_local(&item.position(&self.home)?)?);
        }
        Ok(out)
    }
}
