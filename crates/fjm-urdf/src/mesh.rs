//! Mesh files named by `<mesh filename>`: where to look for them, and STL triangles.
//!
//! A reference is resolved in this order: `package://pkg/rest` against every search path
//! as `dir/pkg/rest`, then `dir/rest`; `file://` and plain paths as absolute paths, or
//! relative to the URDF's directory, then to every search path. These are the rules
//! `fjm-collision` follows for collision meshes.
//!
//! ```
//! use std::path::{Path, PathBuf};
//! let c = fjm_urdf::mesh::candidates("package://arm/meshes/a.stl", None, &[PathBuf::from("/m")]);
//! assert_eq!(c, [Path::new("/m/arm/meshes/a.stl"), Path::new("/m/meshes/a.stl")]);
//! let c = fjm_urdf::mesh::candidates("meshes/a.stl", Some(Path::new("/robot")), &[]);
//! assert_eq!(c, [Path::new("/robot/meshes/a.stl")]);
//! ```

use std::path::{Path, PathBuf};

/// Candidate files for a URDF mesh reference, in search order (`base_dir`: the URDF's
/// directory, when known).
pub fn candidates(filename: &str, base_dir: Option<&Path>, mesh_paths: &[PathBuf]) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Some(rest) = filename.strip_prefix("package://") {
        let after_pkg = rest.split_once('/').map(|(_, r)| r);
        for d in mesh_paths {
            out.push(d.join(rest));
            if let Some(r) = after_pkg {
                out.push(d.join(r));
            }
        }
    } else {
        let p = Path::new(filename.strip_prefix("file://").unwrap_or(filename));
        if p.is_absolute() {
            out.push(p.to_path_buf());
        } else {
            out.extend(base_dir.map(|b| b.join(p)));
            out.extend(mesh_paths.iter().map(|d| d.join(p)));
        }
    }
    out
}

/// The first candidate that is a file, or why there is none.
///
/// # Errors
/// A sentence: "cannot be resolved (no mesh search path given)" or "not found (tried …)".
pub fn resolve(filename: &str, base_dir: Option<&Path>, mesh_paths: &[PathBuf]) -> Result<PathBuf, String> {
    let tried = candidates(filename, base_dir, mesh_paths);
    tried.iter().find(|p| p.is_file()).cloned().ok_or_else(|| {
        if tried.is_empty() {
            "cannot be resolved (no mesh search path given)".to_string()
        } else {
            format!("not found (tried {})", tried.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "))
        }
    })
}

/// The triangles of an STL file (binary, or ASCII starting with `solid`): three vertices
/// each, in file order.
///
/// # Errors
/// A sentence saying what is wrong (size, syntax, a non-finite vertex, no triangle).
pub fn read_stl_triangles(bytes: &[u8]) -> Result<Vec<[[f32; 3]; 3]>, String> {
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if n.checked_mul(50).and_then(|b| b.checked_add(84)) == Some(bytes.len()) {
            let f = |o: usize| f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
            let tris = (0..n)
                .map(|t| {
                    let b = 84 + 50 * t + 12;
                    [0, 1, 2].map(|v| [0, 1, 2].map(|k| f(b + 12 * v + 4 * k)))
                })
                .collect();
            return checked(tris);
        }
    }
    let text = std::str::from_utf8(bytes).map_err(|_| "neither binary (size does not match the triangle count) nor ASCII".to_string())?;
    if !text.trim_start().starts_with("solid") {
        return Err("neither binary (size does not match the triangle count) nor ASCII (`solid`)".into());
    }
    let mut verts = Vec::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        if it.next() == Some("vertex") {
            let v: Vec<f32> =
                it.map(|t| t.parse::<f32>().map_err(|_| format!("bad vertex `{}`", line.trim()))).collect::<Result<_, _>>()?;
            let [x, y, z] = v[..] else { return Err(format!("bad vertex `{}`", line.trim())) };
            verts.push([x, y, z]);
        }
    }
    if verts.len() % 3 != 0 {
        return Err(format!("{} vertices, not a whole number of triangles", verts.len()));
    }
    checked(verts.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

fn checked(tris: Vec<[[f32; 3]; 3]>) -> Result<Vec<[[f32; 3]; 3]>, String> {
    if tris.is_empty() {
        return Err("no triangle".into());
    }
    if tris.iter().flatten().flatten().any(|x| !x.is_finite()) {
        return Err("a vertex is not finite".into());
    }
    Ok(tris)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_and_binary() {
        let ascii = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        assert_eq!(read_stl_triangles(ascii.as_bytes()).unwrap(), vec![[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]]);
        let mut bin = vec![0u8; 80];
        bin.extend_from_slice(&2u32.to_le_bytes());
        for t in 0..2 {
            bin.extend_from_slice(&[0u8; 12]);
            for v in [[0.0f32, 0.0, t as f32], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
                for x in v {
                    bin.extend_from_slice(&x.to_le_bytes());
                }
            }
            bin.extend_from_slice(&[0u8; 2]);
        }
        let tris = read_stl_triangles(&bin).unwrap();
        assert_eq!(tris.len(), 2);
        assert_eq!(tris[1][0], [0.0, 0.0, 1.0]);
        assert!(read_stl_triangles(b"garbage").is_err());
        assert!(read_stl_triangles(b"solid x\nvertex 0 0 0\nendsolid").is_err());
        assert!(read_stl_triangles(b"solid x\nvertex 0 0 nan\nvertex 0 0 0\nvertex 0 0 0\n").is_err());
    }

    #[test]
    fn resolution() {
        assert!(candidates("package://pkg/a.stl", None, &[]).is_empty());
        assert!(resolve("package://pkg/a.stl", None, &[]).unwrap_err().contains("no mesh search path"));
        assert!(resolve("/nonexistent/a.stl", None, &[]).unwrap_err().contains("/nonexistent/a.stl"));
        assert_eq!(candidates("file:///m/a.stl", None, &[]), [PathBuf::from("/m/a.stl")]);
    }
}
