//! `fly.csv` and `obstacles.csv` (docs/formats.md section 4).

use std::fmt::Write as _;

use super::sim::Row;
use super::world::World;

/// The header of `fly.csv`.
pub const FLY_CSV_HEADER: &str = "t,x,y,z,vx,vy,vz,x_ref,y_ref,z_ref,vx_ref,vy_ref,vz_ref,\
ax_cmd,ay_cmd,az_cmd,nearest,nearest_clearance_m,replan_ms";

/// The header of `obstacles.csv`.
pub const OBSTACLES_CSV_HEADER: &str = "t,name,x,y,z";

/// `fly.csv`: one row per recorded instant; `nearest` and `nearest_clearance_m` empty with
/// no obstacle present, `replan_ms` empty when no replan was made since the previous row.
pub fn fly_csv(world: &World<'_>, rows: &[Row]) -> String {
    let mut s = String::with_capacity(64 + rows.len() * 240);
    s.push_str(FLY_CSV_HEADER);
    s.push('\n');
    for r in rows {
        let _ = write!(s, "{}", r.t);
        for v in [r.p, r.v, r.p_ref, r.v_ref, r.a_cmd] {
            let _ = write!(s, ",{},{},{}", v.x, v.y, v.z);
        }
        match r.nearest {
            Some((i, d)) => {
                let _ = write!(s, ",{},{d}", quoted(world.name(i)));
            }
            None => s.push_str(",,"),
        }
        match r.replan_ms {
            Some(ms) => {
                let _ = writeln!(s, ",{ms:.3}");
            }
            None => s.push_str(",\n"),
        }
    }
    s
}

/// `obstacles.csv`: the centre of every obstacle that moves, appears or vanishes, at every
/// recorded instant while it exists, in long form (time, then file order).
pub fn obstacles_csv(world: &World<'_>, rows: &[Row]) -> String {
    let mut s = String::from(OBSTACLES_CSV_HEADER);
    s.push('\n');
    for r in rows {
        for i in (0..world.rest.len()).filter(|&i| world.moving[i]) {
            if world.motions[i].present(r.t) {
                let c = world.centre(i, r.t);
                let _ = writeln!(
                    s,
                    "{},{},{},{},{}",
                    r.t,
                    quoted(world.name(i)),
                    c.x,
                    c.y,
                    c.z
                );
            }
        }
    }
    s
}

/// A name as a CSV field: quoted when it holds a comma, a quote or a line break.
fn quoted(name: &str) -> String {
    if name.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", name.replace('"', "\"\""))
    } else {
        name.to_owned()
    }
}
