//! The scene as the TOML text of a scenario file (README.md, "Scenario files").

use std::fmt::Write as _;

use crate::model::{Ground, Obstacle, STATED_CLEARANCE, Scene, Shape, length};

/// A number as TOML writes it: a float with 3 decimals (the generator rounds to the mm).
pub fn num(x: f64) -> String {
    format!("{x:.3}")
}

fn vec3(v: [f64; 3]) -> String {
    format!("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2]))
}

/// The `key = value` pairs of a shape.
fn shape_keys(s: &Shape) -> Vec<(&'static str, String)> {
    match s {
        Shape::Cuboid { center, half, yaw } => vec![
            ("kind", "\"cuboid\"".into()),
            ("center", vec3(*center)),
            ("half_extents", vec3(*half)),
            ("rotation", format!("[0.0, 0.0, {}]", num(*yaw))),
        ],
        Shape::Ball { center, radius } => vec![
            ("kind", "\"ball\"".into()),
            ("center", vec3(*center)),
            ("radius", num(*radius)),
        ],
        Shape::Cylinder {
            center,
            radius,
            half_height,
        } => vec![
            ("kind", "\"cylinder\"".into()),
            ("center", vec3(*center)),
            ("radius", num(*radius)),
            ("half_height", num(*half_height)),
        ],
    }
}

fn obstacle(out: &mut String, o: &Obstacle) {
    let _ = writeln!(out, "\n[[obstacle]]\nname = \"{}\"", o.name);
    if let Some(e) = o.epsilon {
        let _ = writeln!(out, "epsilon = {}", num(e));
    }
    if let [one] = o.parts.as_slice() {
        // The keys of a single shape, one per line.
        for (k, v) in shape_keys(one) {
            let _ = writeln!(out, "{k} = {v}");
        }
    } else {
        out.push_str("kind = \"compound\"\nparts = [\n");
        for p in &o.parts {
            let keys: Vec<String> = shape_keys(p)
                .into_iter()
                .map(|(k, v)| format!("{k} = {v}"))
                .collect();
            let _ = writeln!(out, "  {{ {} }},", keys.join(", "));
        }
        out.push_str("]\n");
    }
}

/// The certificate as comment lines: one `# certificate = [x, y, z]` line per vertex.
fn certificate(out: &mut String, scene: &Scene) {
    let _ = writeln!(
        out,
        "#\n# Certificate: a polyline of {} points, {} m long, from the start to the target, \
         with a clearance of at least {} m from every obstacle and the ground:",
        scene.certificate.len(),
        num(length(&scene.certificate)),
        num(STATED_CLEARANCE)
    );
    for p in &scene.certificate {
        let _ = writeln!(out, "# certificate = {}", vec3(*p));
    }
}

/// The TOML text of the scene.
pub fn toml(scene: &Scene) -> String {
    let mut out = String::new();
    for line in &scene.comment {
        let _ = writeln!(out, "# {line}");
    }
    certificate(&mut out, scene);
    let _ = writeln!(
        out,
        "name = \"{}\"\ndescription = \"{}\"\n\n[space]\nmin = {}\nmax = {}",
        scene.name,
        scene.description,
        vec3(scene.min),
        vec3(scene.max)
    );
    let _ = writeln!(
        out,
        "\n[mission]\nstart = {}\ntarget = {}",
        vec3(scene.start),
        vec3(scene.target)
    );
    for (table, keys) in &scene.tables {
        if keys.is_empty() {
            continue;
        }
        let _ = writeln!(out, "\n[{table}]");
        for (k, v) in keys {
            let _ = writeln!(out, "{k} = {v}");
        }
    }
    match &scene.ground {
        Ground::None => {}
        Ground::Plane(h) => {
            let _ = writeln!(out, "\n[ground]\nkind = \"plane\"\nheight = {}", num(*h));
        }
        Ground::Peaks {
            base,
            peaks,
            resolution,
            ..
        } => {
            let _ = writeln!(
                out,
                "\n[ground]\nkind = \"peaks\"\nbase = {}\nresolution = {}\npeaks = [",
                num(*base),
                num(*resolution)
            );
            for p in peaks {
                let _ = writeln!(
                    out,
                    "  {{ center = [{}, {}], height = {}, sigma = [{}, {}] }},",
                    num(p.center[0]),
                    num(p.center[1]),
                    num(p.height),
                    num(p.sigma[0]),
                    num(p.sigma[1])
                );
            }
            out.push_str("]\n");
        }
    }
    for o in &scene.obstacles {
        obstacle(&mut out, o);
    }
    out
}
