//! `QGC WPL 110` waypoint files, the plain-text mission format that QGroundControl, Mission
//! Planner and MAVSDK load (MAVLink's "Mission Plain-Text File Format").
//!
//! The first line is `QGC WPL 110`; each further line is one item of 12 tab-separated fields
//!
//! ```text
//! INDEX CURRENT_WP COORD_FRAME COMMAND P1 P2 P3 P4 X/LAT Y/LON Z/ALT AUTOCONTINUE
//! ```
//!
//! Row 0 is the home position (current 1, frame 0 = altitude above mean sea level, command
//! 16); rows 1.. are the mission's items (current 0, frame 3 = altitude relative to home).
//!
//! # Number formatting (written)
//! * `INDEX`, `CURRENT_WP`, `COORD_FRAME`, `COMMAND`, `AUTOCONTINUE`: integers;
//! * `P1`–`P4`: 6 decimal places (`0.000000`), an unset param as `nan`;
//! * latitude and longitude: 9 decimal places (at most 0.11 mm of rounding on the ground);
//! * altitude: 3 decimal places (m, so at most 0.5 mm of rounding).
//!
//! Lines end with `\n`, the last one too. The reader accepts `\r\n`, any run of tabs or
//! spaces between fields (fields never contain spaces) and ignores blank lines.

use std::fmt::Write as _;

use crate::error::MissionError;
use crate::geo::Geodetic;
use crate::mission::{
    Command, FRAME_GLOBAL, FRAME_GLOBAL_RELATIVE_ALT, Mission, MissionItem, MissionSettings,
};

/// The first line of the format.
pub const HEADER: &str = "QGC WPL 110";

fn param(p: Option<f64>) -> String {
    p.map_or_else(|| "nan".to_owned(), |v| format!("{v:.6}"))
}

/// One row; `params` as written by [`param`].
#[allow(clippy::too_many_arguments)]
fn row(
    out: &mut String,
    index: usize,
    current: u8,
    frame: u8,
    command: u16,
    params: &[Option<f64>; 4],
    lat: f64,
    lon: f64,
    alt: f64,
    auto_continue: bool,
) {
    // Writing into a String cannot fail.
    let _ = writeln!(
        out,
        "{index}\t{current}\t{frame}\t{command}\t{}\t{}\t{}\t{}\t{lat:.9}\t{lon:.9}\t{alt:.3}\t{}",
        param(params[0]),
        param(params[1]),
        param(params[2]),
        param(params[3]),
        u8::from(auto_continue),
    );
}

/// The `QGC WPL 110` text of a mission.
///
/// # Errors
/// As [`Mission::validate`].
pub fn write_wpl(mission: &Mission) -> Result<String, MissionError> {
    mission.validate()?;
    let mut out = String::new();
    out.push_str(HEADER);
    out.push('\n');
    let h = &mission.home;
    row(
        &mut out,
        0,
        1,
        FRAME_GLOBAL,
        Command::Waypoint.code(),
        &[Some(0.0); 4],
        h.lat_deg,
        h.lon_deg,
        h.alt_m,
        true,
    );
    for (k, it) in mission.items.iter().enumerate() {
        row(
            &mut out,
            k + 1,
            0,
            FRAME_GLOBAL_RELATIVE_ALT,
            it.command.code(),
            &it.params,
            it.lat_deg,
            it.lon_deg,
            it.rel_alt_m,
            it.auto_continue,
        );
    }
    Ok(out)
}

fn wpl_err(line: usize, reason: impl Into<String>) -> MissionError {
    MissionError::Wpl {
        line,
        reason: reason.into(),
    }
}

fn int(field: &str, line: usize, name: &str) -> Result<i64, MissionError> {
    field
        .parse::<i64>()
        .map_err(|_| wpl_err(line, format!("{name} {field:?} is not an integer")))
}

fn real(field: &str, line: usize, name: &str) -> Result<f64, MissionError> {
    let v = field
        .parse::<f64>()
        .map_err(|_| wpl_err(line, format!("{name} {field:?} is not a number")))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(wpl_err(
            line,
            format!("{name} must be finite, got {field:?}"),
        ))
    }
}

fn flag(field: &str, line: usize, name: &str) -> Result<bool, MissionError> {
    match field {
        "0" => Ok(false),
        "1" => Ok(true),
        _ => Err(wpl_err(
            line,
            format!("{name} must be 0 or 1, got {field:?}"),
        )),
    }
}

/// Reads a `QGC WPL 110` file back into a mission. Row 0 must be the home position (frame 0,
/// command 16); the other rows must be commands 16, 21 or 22 in frame 3 or frame 0 (converted
/// to relative with the home altitude), numbered 1, 2, ... in order. Params 1–4 may be `nan`
/// (unset); coordinates must be finite. The format carries no vehicle information: firmware,
/// vehicle type and speeds take the [`MissionSettings`] defaults.
///
/// # Errors
/// [`MissionError::Wpl`] (with the line number) for a wrong header, a row without 12 fields,
/// a field that does not parse, a wrong index or home row; [`MissionError::UnsupportedItem`]
/// for another command or frame; and the errors of [`Mission::validate`].
pub fn parse_wpl(text: &str) -> Result<Mission, MissionError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l.trim_end_matches('\r')));
    match lines.next() {
        Some((_, l)) if l.trim() == HEADER => {}
        _ => return Err(wpl_err(1, format!("the first line must be {HEADER:?}"))),
    }
    let mut home = None;
    let mut items = Vec::new();
    let mut expected = 0usize;
    for (line, l) in lines {
        if l.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = l.split_whitespace().collect();
        if f.len() != 12 {
            return Err(wpl_err(
                line,
                format!("expected 12 fields, got {}", f.len()),
            ));
        }
        let index = int(f[0], line, "INDEX")?;
        if usize::try_from(index).ok() != Some(expected) {
            return Err(wpl_err(line, format!("INDEX {index}, expected {expected}")));
        }
        flag(f[1], line, "CURRENT_WP")?;
        let frame = int(f[2], line, "COORD_FRAME")?;
        let command = int(f[3], line, "COMMAND")?;
        let mut params = [None; 4];
        for (k, slot) in params.iter_mut().enumerate() {
            let s = f[4 + k];
            *slot = if s.eq_ignore_ascii_case("nan") {
                None
            } else {
                Some(real(s, line, "P1-P4")?)
            };
        }
        let lat = real(f[8], line, "X/LAT")?;
        let lon = real(f[9], line, "Y/LON")?;
        let alt = real(f[10], line, "Z/ALT")?;
        let auto_continue = flag(f[11], line, "AUTOCONTINUE")?;
        if expected == 0 {
            if frame != i64::from(FRAME_GLOBAL) || command != i64::from(Command::Waypoint.code()) {
                return Err(wpl_err(
                    line,
                    "row 0 must be the home position (frame 0, command 16)",
                ));
            }
            home = Some(Geodetic::new(lat, lon, alt)?);
        } else {
            let index = expected - 1;
            let h: Geodetic = home.ok_or_else(|| wpl_err(line, "no home row"))?;
            let command = Command::from_code(command).ok_or(MissionError::UnsupportedItem {
                index,
                what: "command",
                value: command,
            })?;
            let rel_alt_m = match u8::try_from(frame) {
                Ok(FRAME_GLOBAL_RELATIVE_ALT) => alt,
                Ok(FRAME_GLOBAL) => alt - h.alt_m,
                _ => {
                    return Err(MissionError::UnsupportedItem {
                        index,
                        what: "frame",
                        value: frame,
                    });
                }
            };
            items.push(MissionItem {
                command,
                params,
                lat_deg: lat,
                lon_deg: lon,
                rel_alt_m,
                auto_continue,
            });
        }
        expected += 1;
    }
    let home = home.ok_or_else(|| wpl_err(1, "no home row"))?;
    let d = MissionSettings::default();
    let m = Mission {
        home,
        items,
        firmware_type: d.firmware_type,
        vehicle_type: d.vehicle_type,
        cruise_speed: d.cruise_speed,
        hover_speed: d.hover_speed,
    };
    m.validate()?;
    Ok(m)
}
