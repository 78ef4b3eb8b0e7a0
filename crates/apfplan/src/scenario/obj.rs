//! Wavefront OBJ meshes (`kind = "mesh"` obstacles): vertices and faces only.
//!
//! Read: `v x y z [w]` (w ignored) and `f i j k ...` with indices written `i`, `i/t`, `i/t/n` or
//! `i//n`, 1-based, negative counting back from the latest vertex; polygons are split into a
//! fan of triangles around their first vertex. Ignored: comments (`#`), normals, texture
//! coordinates, groups, objects, smoothing, materials, lines and points (they do not change a
//! solid's shape). Anything else, a malformed number or an index out of range is an error
//! naming the line.

/// The most triangles a mesh obstacle may have.
pub const MAX_TRIANGLES: usize = 1_000_000;

/// A triangle mesh as read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjMesh {
    /// Vertex positions, m.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as 0-based vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

/// A problem in an OBJ file: the 1-based line (0 for the whole file) and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ObjError {
    /// 1-based line.
    pub line: usize,
    /// 1-based column in characters, 0 when the problem is the whole line.
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

/// Parses the vertices and faces of an OBJ file.
///
/// # Errors
/// An [`ObjError`] for a malformed vertex or face, an index out of range, a face of fewer
/// than three vertices, an unknown statement, more than [`MAX_TRIANGLES`] triangles, or a file
/// with no face.
pub fn parse(text: &str) -> Result<ObjMesh, ObjError> {
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let n = i + 1;
        let e = |message: String| ObjError {
            line: n,
            column: 0,
            message,
        };
        let line = raw.split('#').next().unwrap_or("").trim();
        let mut tokens = line.split_whitespace();
        let Some(tag) = tokens.next() else { continue };
        match tag {
            "v" => {
                let mut c = [0.0; 3];
                for slot in &mut c {
                    let t = tokens
                        .next()
                        .ok_or_else(|| e("a vertex needs three coordinates".into()))?;
                    *slot = t
                        .parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| e(format!("expected a finite number, got `{t}`")))?;
                }
                vertices.push(c);
            }
            "f" => {
                let mut idx: Vec<u32> = Vec::new();
                for t in tokens {
                    // A polygon of k vertices fans into k - 2 triangles: refuse a face that
                    // would pass the limit at its first index too many, before collecting
                    // the rest of the line.
                    if triangles.len() + idx.len().saturating_sub(1) > MAX_TRIANGLES {
                        let offset = t.as_ptr() as usize - raw.as_ptr() as usize;
                        return Err(ObjError {
                            line: n,
                            column: raw[..offset].chars().count() + 1,
                            message: format!(
                                "more than {MAX_TRIANGLES} triangles (the limit) with this face"
                            ),
                        });
                    }
                    let first = t.split('/').next().unwrap_or("");
                    let k: i64 = first
                        .parse()
                        .map_err(|_| e(format!("expected a vertex index, got `{t}`")))?;
                    let count = i64::try_from(vertices.len()).unwrap_or(i64::MAX);
                    let zero_based = if k > 0 { k - 1 } else { count + k };
                    if k == 0 || zero_based < 0 || zero_based >= count {
                        return Err(e(format!(
                            "vertex index {k} out of range (the file has {count} {} so far)",
                            if count == 1 { "vertex" } else { "vertices" }
                        )));
                    }
                    idx.push(u32::try_from(zero_based).map_err(|_| e("index too large".into()))?);
                }
                if idx.len() < 3 {
                    return Err(e(format!(
                        "a face needs 3 or more vertices, got {}",
                        idx.len()
                    )));
                }
                for w in 1..idx.len() - 1 {
                    triangles.push([idx[0], idx[w], idx[w + 1]]);
                }
            }
            "vn" | "vt" | "vp" | "g" | "o" | "s" | "usemtl" | "mtllib" | "l" | "p" => {}
            other => return Err(e(format!("unknown OBJ statement `{other}`"))),
        }
    }
    if triangles.is_empty() {
        return Err(ObjError {
            line: 0,
            column: 0,
            message: "no face (`f`) in the file".into(),
        });
    }
    Ok(ObjMesh {
        vertices,
        triangles,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quads_fan_and_negative_indices() {
        let m =
            parse("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1/1/1 2//1 3 4\nf -1 -2 -3\n").unwrap();
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [3, 2, 1]]);
    }

    #[test]
    fn errors_name_the_line() {
        assert_eq!(parse("v 0 0 0\nf 1 2 3\n").unwrap_err().line, 2);
        assert_eq!(parse("v 0 0 x\n").unwrap_err().line, 1);
        assert_eq!(parse("v 0 0 0\n").unwrap_err().line, 0);
        assert_eq!(parse("v 0 0 0\nbogus\n").unwrap_err().line, 2);
    }

    #[test]
    fn a_face_past_the_triangle_limit_is_refused_at_its_index() {
        let head = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        // MAX_TRIANGLES + 2 indices fan into exactly MAX_TRIANGLES triangles.
        let fits = format!("{head}f{}\n", " 1".repeat(MAX_TRIANGLES + 2));
        assert_eq!(parse(&fits).map(|m| m.triangles.len()), Ok(MAX_TRIANGLES));
        let over = format!("{head}f{}\n", " 1".repeat(MAX_TRIANGLES + 10));
        let e = parse(&over).unwrap_err();
        // "f" then " 1" per index: index k (0-based) starts at column 2 k + 3.
        assert_eq!((e.line, e.column), (4, 2 * (MAX_TRIANGLES + 2) + 3));
        assert!(
            e.message.contains("more than 1000000 triangles"),
            "{}",
            e.message
        );
    }
}
