//! QGroundControl `.plan` files (JSON), as its developer guide "Plan File Format" documents
//! them: `fileType` `"Plan"`, `version` 1, `groundStation`, a `mission` object (version 2)
//! with `firmwareType`, `vehicleType`, `cruiseSpeed`, `hoverSpeed`, `globalPlanAltitudeMode`,
//! `plannedHomePosition` `[lat, lon, alt]` and `items`, a `geoFence` (`circles` empty,
//! `polygons`, version 2) and empty `rallyPoints` (`points`, version 2).
//!
//! # The geofence
//! [`write_plan_fenced`] writes each [`FencePolygon`] as QGroundControl's fence polygon object
//! `{"inclusion": bool, "polygon": [[lat, lon], ...], "version": 1}` in `geoFence.polygons`;
//! [`write_plan`] writes none. The format has no fence altitude: a ceiling is the vehicle's
//! own fence parameter, not part of the file.
//!
//! Each item is a `SimpleItem` with `autoContinue`, `command`, `doJumpId` (1, 2, ...),
//! `frame` 3 and the seven MAVLink `params` (params 5–7 latitude, longitude, altitude above
//! home), and the altitude keys QGroundControl writes for an item with a position:
//! `Altitude` (= param 7), `AltitudeMode` 1 (relative to home) and `AMSLAltAboveTerrain`
//! `null` (only used in terrain modes).
//!
//! # Layout
//! Keys are written in byte order (as QGroundControl's JSON writer does), indented by four
//! spaces, with a final newline. A number with an integral value below `1e15` in magnitude is
//! written as an integer (`0`, `40`), any other as the shortest decimal that reads back to the
//! same `f64`, so coordinates survive a round trip exactly.

use serde_json::{Map, Value};

use crate::error::MissionError;
use crate::geo::Geodetic;
use crate::mission::{
    Command, FRAME_GLOBAL, FRAME_GLOBAL_RELATIVE_ALT, Mission, MissionItem, MissionSettings,
};

/// The `groundStation` this crate writes.
pub const GROUND_STATION: &str = "apfplan";

/// QGroundControl's `AltitudeMode` for altitudes relative to home.
const ALTITUDE_MODE_RELATIVE: i64 = 1;

/// A JSON number: an integer when the value is integral and small, else the float.
#[allow(clippy::cast_possible_truncation)]
fn num(v: f64) -> Value {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        // Exact: |v| < 1e15 < 2^63 and v is integral.
        Value::from(v as i64)
    } else {
        Value::from(v)
    }
}

fn object(pairs: Vec<(&str, Value)>) -> Value {
    // Inserted in byte order so the output is the same with or without key-order
    // preservation in serde_json.
    let mut pairs = pairs;
    pairs.sort_by(|a, b| a.0.cmp(b.0));
    let mut m = Map::new();
    for (k, v) in pairs {
        m.insert(k.to_owned(), v);
    }
    Value::Object(m)
}

fn item_json(item: &MissionItem, jump_id: usize) -> Value {
    let mut params: Vec<Value> = item
        .params
        .iter()
        .map(|p| p.map_or(Value::Null, num))
        .collect();
    params.extend([num(item.lat_deg), num(item.lon_deg), num(item.rel_alt_m)]);
    object(vec![
        ("AMSLAltAboveTerrain", Value::Null),
        ("Altitude", num(item.rel_alt_m)),
        ("AltitudeMode", Value::from(ALTITUDE_MODE_RELATIVE)),
        ("autoContinue", Value::from(item.auto_continue)),
        ("command", Value::from(item.command.code())),
        ("doJumpId", Value::from(jump_id)),
        ("frame", Value::from(FRAME_GLOBAL_RELATIVE_ALT)),
        ("params", Value::Array(params)),
        ("type", Value::from("SimpleItem")),
    ])
}

/// One polygon of a `.plan` geofence.
#[derive(Clone, Debug, PartialEq)]
pub struct FencePolygon {
    /// `true`: the vehicle must stay inside (`"inclusion": true`); `false`: outside it.
    pub inclusion: bool,
    /// The vertices `[latitude, longitude]`, degrees, in order, at least 3 (the polygon closes
    /// itself: the last vertex is not the first repeated).
    pub vertices: Vec<[f64; 2]>,
}

/// The `version` QGroundControl writes in a fence polygon object.
const FENCE_POLYGON_VERSION: i64 = 1;

impl FencePolygon {
    /// At least 3 vertices, each finite with latitude in `[-90, 90]` and longitude in
    /// `[-180, 180]`.
    ///
    /// # Errors
    /// [`MissionError::Plan`] naming the polygon (`geoFence.polygons[i]`) and what is wrong.
    pub fn validate(&self, index: usize) -> Result<(), MissionError> {
        let path = format!("geoFence.polygons[{index}]");
        if self.vertices.len() < 3 {
            return Err(err(&path, "a fence polygon needs at least 3 vertices"));
        }
        for (k, [lat, lon]) in self.vertices.iter().enumerate() {
            if !(lat.is_finite() && lon.is_finite() && lat.abs() <= 90.0 && lon.abs() <= 180.0) {
                return Err(err(
                    &format!("{path}.polygon[{k}]"),
                    format!("[{lat}, {lon}] is not a latitude and longitude in degrees"),
                ));
            }
        }
        Ok(())
    }

    fn to_json(&self) -> Value {
        let vertices = self
            .vertices
            .iter()
            .map(|[lat, lon]| Value::Array(vec![num(*lat), num(*lon)]))
            .collect();
        object(vec![
            ("inclusion", Value::from(self.inclusion)),
            ("polygon", Value::Array(vertices)),
            ("version", Value::from(FENCE_POLYGON_VERSION)),
        ])
    }
}

/// The `.plan` JSON of a mission, with an empty geofence.
///
/// # Errors
/// As [`Mission::validate`].
pub fn write_plan(mission: &Mission) -> Result<String, MissionError> {
    write_plan_fenced(mission, &[])
}

/// The `.plan` JSON of a mission with the geofence `fence` (its polygons in order).
///
/// # Errors
/// As [`Mission::validate`] and [`FencePolygon::validate`].
pub fn write_plan_fenced(
    mission: &Mission,
    fence: &[FencePolygon],
) -> Result<String, MissionError> {
    mission.validate()?;
    for (i, polygon) in fence.iter().enumerate() {
        polygon.validate(i)?;
    }
    let items = mission
        .items
        .iter()
        .enumerate()
        .map(|(k, it)| item_json(it, k + 1))
        .collect();
    let doc = object(vec![
        ("fileType", Value::from("Plan")),
        (
            "geoFence",
            object(vec![
                ("circles", Value::Array(vec![])),
                (
                    "polygons",
                    Value::Array(fence.iter().map(FencePolygon::to_json).collect()),
                ),
                ("version", Value::from(2)),
            ]),
        ),
        ("groundStation", Value::from(GROUND_STATION)),
        (
            "mission",
            object(vec![
                ("cruiseSpeed", num(mission.cruise_speed)),
                ("firmwareType", Value::from(mission.firmware_type)),
                (
                    "globalPlanAltitudeMode",
                    Value::from(ALTITUDE_MODE_RELATIVE),
                ),
                ("hoverSpeed", num(mission.hover_speed)),
                ("items", Value::Array(items)),
                (
                    "plannedHomePosition",
                    Value::Array(vec![
                        num(mission.home.lat_deg),
                        num(mission.home.lon_deg),
                        num(mission.home.alt_m),
                    ]),
                ),
                ("vehicleType", Value::from(mission.vehicle_type)),
                ("version", Value::from(2)),
            ]),
        ),
        (
            "rallyPoints",
            object(vec![
                ("points", Value::Array(vec![])),
                ("version", Value::from(2)),
            ]),
        ),
        ("version", Value::from(1)),
    ]);
    let mut out = Vec::new();
    let fmt = serde_json::ser::PrettyFormatter::with_indent(b"    ");
    let mut ser = serde_json::Serializer::with_formatter(&mut out, fmt);
    serde::Serialize::serialize(&doc, &mut ser).map_err(|e| MissionError::Plan {
        path: String::new(),
        reason: e.to_string(),
    })?;
    out.push(b'\n');
    String::from_utf8(out).map_err(|e| MissionError::Plan {
        path: String::new(),
        reason: e.to_string(),
    })
}

fn err(path: &str, reason: impl Into<String>) -> MissionError {
    MissionError::Plan {
        path: path.to_owned(),
        reason: reason.into(),
    }
}

fn get<'a>(obj: &'a Map<String, Value>, path: &str, key: &str) -> Result<&'a Value, MissionError> {
    obj.get(key)
        .ok_or_else(|| err(&join(path, key), "required key is missing"))
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_owned()
    } else {
        format!("{path}.{key}")
    }
}

fn as_obj<'a>(v: &'a Value, path: &str) -> Result<&'a Map<String, Value>, MissionError> {
    v.as_object().ok_or_else(|| err(path, "expected an object"))
}

fn as_f64(v: &Value, path: &str) -> Result<f64, MissionError> {
    v.as_f64().ok_or_else(|| err(path, "expected a number"))
}

fn as_int(v: &Value, path: &str) -> Result<i64, MissionError> {
    v.as_i64().ok_or_else(|| err(path, "expected an integer"))
}

fn as_u32(v: &Value, path: &str) -> Result<u32, MissionError> {
    u32::try_from(as_int(v, path)?).map_err(|_| err(path, "expected a non-negative integer"))
}

fn opt_speed(
    obj: &Map<String, Value>,
    path: &str,
    key: &str,
    default: f64,
) -> Result<f64, MissionError> {
    obj.get(key)
        .map_or(Ok(default), |v| as_f64(v, &join(path, key)))
}

/// Reads a `.plan` file's mission back (after QGroundControl's own checks of `fileType`,
/// `version` and a string `groundStation`): home and `SimpleItem`s with commands 16, 21, 22 in
/// frame 3 (relative altitude) or frame 0 (altitude above mean sea level, converted to
/// relative with the planned home's altitude). `params` are authoritative; the `Altitude`
/// keys are not needed. Missing `cruiseSpeed` / `hoverSpeed` / `vehicleType` (optional in
/// the format) take the [`MissionSettings`] defaults. The fence is [`parse_fence`]'s; rally
/// points are not read.
///
/// # Errors
/// [`MissionError::Plan`] for invalid JSON or a missing or mistyped field (naming its path),
/// [`MissionError::UnsupportedItem`] for another item type, command or frame, and the errors
/// of [`Mission::validate`].
pub fn parse_plan(text: &str) -> Result<Mission, MissionError> {
    let doc: Value = serde_json::from_str(text).map_err(|e| err("", e.to_string()))?;
    let root = as_obj(&doc, "")?;
    if get(root, "", "fileType")?.as_str() != Some("Plan") {
        return Err(err("fileType", "must be \"Plan\""));
    }
    if !get(root, "", "groundStation")?.is_string() {
        return Err(err("groundStation", "expected a string"));
    }
    if as_int(get(root, "", "version")?, "version")? != 1 {
        return Err(err("version", "only version 1 is read"));
    }
    let mission = as_obj(get(root, "", "mission")?, "mission")?;
    let mp = "mission";
    if as_int(get(mission, mp, "version")?, "mission.version")? != 2 {
        return Err(err("mission.version", "only version 2 is read"));
    }
    let defaults = MissionSettings::default();
    let firmware_type = as_u32(get(mission, mp, "firmwareType")?, "mission.firmwareType")?;
    let vehicle_type = mission
        .get("vehicleType")
        .map_or(Ok(defaults.vehicle_type), |v| {
            as_u32(v, "mission.vehicleType")
        })?;
    let cruise_speed = opt_speed(mission, mp, "cruiseSpeed", defaults.cruise_speed)?;
    let hover_speed = opt_speed(mission, mp, "hoverSpeed", defaults.hover_speed)?;
    let hp = "mission.plannedHomePosition";
    let home = get(mission, mp, "plannedHomePosition")?
        .as_array()
        .filter(|a| a.len() == 3)
        .ok_or_else(|| err(hp, "expected [latitude, longitude, altitude]"))?;
    let home = Geodetic::new(
        as_f64(&home[0], hp)?,
        as_f64(&home[1], hp)?,
        as_f64(&home[2], hp)?,
    )?;
    let items_v = get(mission, mp, "items")?
        .as_array()
        .ok_or_else(|| err("mission.items", "expected an array"))?;
    let mut items = Vec::with_capacity(items_v.len());
    for (index, v) in items_v.iter().enumerate() {
        items.push(parse_item(index, v, &home)?);
    }
    let m = Mission {
        home,
        items,
        firmware_type,
        vehicle_type,
        cruise_speed,
        hover_speed,
    };
    m.validate()?;
    Ok(m)
}

/// Reads a `.plan` file's geofence polygons back (`geoFence.polygons`, version 2 of the
/// fence; a file without `geoFence` has none). Circles are not read.
///
/// # Errors
/// [`MissionError::Plan`] for invalid JSON or a missing or mistyped field (naming its path),
/// and the errors of [`FencePolygon::validate`].
pub fn parse_fence(text: &str) -> Result<Vec<FencePolygon>, MissionError> {
    let doc: Value = serde_json::from_str(text).map_err(|e| err("", e.to_string()))?;
    let root = as_obj(&doc, "")?;
    let Some(fence) = root.get("geoFence") else {
        return Ok(Vec::new());
    };
    let fp = "geoFence";
    let fence = as_obj(fence, fp)?;
    if as_int(get(fence, fp, "version")?, "geoFence.version")? != 2 {
        return Err(err("geoFence.version", "only version 2 is read"));
    }
    let polygons = get(fence, fp, "polygons")?
        .as_array()
        .ok_or_else(|| err("geoFence.polygons", "expected an array"))?;
    let mut out = Vec::with_capacity(polygons.len());
    for (i, v) in polygons.iter().enumerate() {
        let pp = format!("geoFence.polygons[{i}]");
        let o = as_obj(v, &pp)?;
        let inclusion = get(o, &pp, "inclusion")?
            .as_bool()
            .ok_or_else(|| err(&join(&pp, "inclusion"), "expected true or false"))?;
        let vp = join(&pp, "polygon");
        let vertices = get(o, &pp, "polygon")?
            .as_array()
            .ok_or_else(|| err(&vp, "expected an array of [latitude, longitude]"))?
            .iter()
            .enumerate()
            .map(|(k, v)| {
                let kp = format!("{vp}[{k}]");
                let pair = v
                    .as_array()
                    .filter(|a| a.len() == 2)
                    .ok_or_else(|| err(&kp, "expected [latitude, longitude]"))?;
                Ok([as_f64(&pair[0], &kp)?, as_f64(&pair[1], &kp)?])
            })
            .collect::<Result<Vec<_>, MissionError>>()?;
        let polygon = FencePolygon {
            inclusion,
            vertices,
        };
        polygon.validate(i)?;
        out.push(polygon);
    }
    Ok(out)
}

/// One `SimpleItem` of `mission.items`.
fn parse_item(index: usize, v: &Value, home: &Geodetic) -> Result<MissionItem, MissionError> {
    let ip = format!("mission.items[{index}]");
    let o = as_obj(v, &ip)?;
    let ty = get(o, &ip, "type")?
        .as_str()
        .ok_or_else(|| err(&join(&ip, "type"), "expected a string"))?;
    if ty != "SimpleItem" {
        return Err(err(
            &join(&ip, "type"),
            format!("unsupported item type {ty:?}"),
        ));
    }
    let code = as_int(get(o, &ip, "command")?, &join(&ip, "command"))?;
    let command = Command::from_code(code).ok_or(MissionError::UnsupportedItem {
        index,
        what: "command",
        value: code,
    })?;
    let frame = as_int(get(o, &ip, "frame")?, &join(&ip, "frame"))?;
    let auto_continue = get(o, &ip, "autoContinue")?
        .as_bool()
        .ok_or_else(|| err(&join(&ip, "autoContinue"), "expected true or false"))?;
    let pp = join(&ip, "params");
    let params = get(o, &ip, "params")?
        .as_array()
        .filter(|a| a.len() == 7)
        .ok_or_else(|| err(&pp, "expected an array of 7 entries"))?;
    let mut p14 = [None; 4];
    for (k, slot) in p14.iter_mut().enumerate() {
        *slot = match &params[k] {
            Value::Null => None,
            v => Some(as_f64(v, &format!("{pp}[{k}]"))?),
        };
    }
    let lat = as_f64(&params[4], &format!("{pp}[4]"))?;
    let lon = as_f64(&params[5], &format!("{pp}[5]"))?;
    let alt = as_f64(&params[6], &format!("{pp}[6]"))?;
    let rel_alt_m = match u8::try_from(frame) {
        Ok(FRAME_GLOBAL_RELATIVE_ALT) => alt,
        Ok(FRAME_GLOBAL) => alt - home.alt_m,
        _ => {
            return Err(MissionError::UnsupportedItem {
                index,
                what: "frame",
                value: frame,
            });
        }
    };
    Ok(MissionItem {
        command,
        params: p14,
        lat_deg: lat,
        lon_deg: lon,
        rel_alt_m,
        auto_continue,
    })
}
