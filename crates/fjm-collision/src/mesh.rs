//! Collision meshes to the convex hull of their vertices: STL (binary and ASCII, read here in
//! f64), COLLADA (`.dae`) and Wavefront OBJ (read by the `mesh-loader` crate: every mesh of
//! the file, with the COLLADA `<unit meter>` applied, vertices in f32 as that
//! crate stores them, a relative rounding of ~6e-8). The format is chosen by the file
//! extension, case-insensitively; the URDF `scale` is applied to the vertices.

use std::path::{Path, PathBuf};

use parry3d_f64::math::Vector;
use parry3d_f64::shape::SharedShape;

/// Candidate files for a URDF mesh reference, in search order.
pub(crate) fn candidates(filename: &str, base_dir: Option<&Path>, mesh_paths: &[PathBuf]) -> Vec<PathBuf> {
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
        let f = filename.strip_prefix("file://").unwrap_or(filename);
        let p = Path::new(f);
        if p.is_absolute() {
            out.push(p.to_path_buf());
        } else {
            if let Some(b) = base_dir {
                out.push(b.join(p));
            }
            for d in mesh_paths {
                out.push(d.join(p));
            }
        }
    }
    out
}

/// The convex hull of the mesh's vertices, scaled; `Err` says why not.
pub(crate) fn load_convex(
    filename: &str,
    scale: &[f64; 3],
    base_dir: Option<&Path>,
    mesh_paths: &[PathBuf],
) -> Result<SharedShape, String> {
    let tried = candidates(filename, base_dir, mesh_paths);
    let Some(path) = tried.iter().find(|p| p.is_file()) else {
        return Err(if tried.is_empty() {
            "cannot be resolved (no mesh search path given)".to_string()
        } else {
            format!("not found (tried {})", tried.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "))
        });
    };
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let format = match ext.as_str() {
        "stl" => "STL",
        "dae" => "COLLADA",
        "obj" => "OBJ",
        _ => return Err(format!("at {} is not a mesh format fjm reads (STL, COLLADA .dae, OBJ)", path.display())),
    };
    let bytes = std::fs::read(path).map_err(|e| format!("cannot be read at {}: {e}", path.display()))?;
    let pts = read_vertices(&bytes, &ext, path).map_err(|e| format!("at {} is not a valid {format} file: {e}", path.display()))?;
    let pts: Vec<Vector> = pts.iter().map(|p| Vector::new(p[0] * scale[0], p[1] * scale[1], p[2] * scale[2])).collect();
    SharedShape::convex_hull(&pts).ok_or_else(|| format!("at {} has a degenerate convex hull", path.display()))
}

/// The vertices of a mesh file of format `ext` (`stl`, `dae` or `obj`, lower case).
pub(crate) fn read_vertices(bytes: &[u8], ext: &str, path: &Path) -> Result<Vec<[f64; 3]>, String> {
    let scene = match ext {
        "stl" => return read_stl(bytes),
        "dae" => mesh_loader::collada::from_slice(bytes),
        // Materials (`mtllib`) are not needed for collision: not read.
        "obj" => mesh_loader::obj::from_slice::<Vec<u8>, _>(bytes, Some(path), |_| Err(std::io::Error::other("not read"))),
        _ => return Err(format!("unknown mesh format `{ext}`")),
    }
    .map_err(|e| e.to_string())?;
    finite(scene.meshes.iter().flat_map(|m| m.vertices.iter().map(|v| v.map(f64::from))).collect())
}

/// The vertices of an STL file (binary, or ASCII starting with `solid`).
pub(crate) fn read_stl(bytes: &[u8]) -> Result<Vec<[f64; 3]>, String> {
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if bytes.len() == 84 + 50 * n {
            let mut out = Vec::with_capacity(3 * n);
            for t in 0..n {
                let tri = &bytes[84 + 50 * t..84 + 50 * (t + 1)];
                for v in 0..3 {
                    let mut p = [0.0; 3];
                    for (k, x) in p.iter_mut().enumerate() {
                        let o = 12 + 12 * v + 4 * k;
                        *x = f64::from(f32::from_le_bytes([tri[o], tri[o + 1], tri[o + 2], tri[o + 3]]));
                    }
                    out.push(p);
                }
            }
            return finite(out);
        }
    }
    let text = std::str::from_utf8(bytes).map_err(|_| "neither binary (size does not match the triangle count) nor ASCII".to_string())?;
    if !text.trim_start().starts_with("solid") {
        return Err("neither binary (size does not match the triangle count) nor ASCII (`solid`)".into());
    }
    let mut out = Vec::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        if it.next() == Some("vertex") {
            let v: Vec<f64> =
                it.map(|t| t.parse::<f64>().map_err(|_| format!("bad vertex `{}`", line.trim()))).collect::<Result<_, _>>()?;
            if v.len() != 3 {
                return Err(format!("bad vertex `{}`", line.trim()));
            }
            out.push([v[0], v[1], v[2]]);
        }
    }
    finite(out)
}

fn finite(v: Vec<[f64; 3]>) -> Result<Vec<[f64; 3]>, String> {
    if v.len() < 4 {
        return Err(format!("{} vertices, a solid needs at least 4", v.len()));
    }
    if v.iter().flatten().any(|x| !x.is_finite()) {
        return Err("a vertex is not finite".into());
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_and_binary_stl() {
        let ascii = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n\
                     facet normal 0 0 1\nouter loop\nvertex 0 0 1\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        assert_eq!(read_stl(ascii.as_bytes()).unwrap().len(), 6);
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
        let p = read_stl(&bin).unwrap();
        assert_eq!(p.len(), 6);
        assert_eq!(p[3], [0.0, 0.0, 1.0]);
        assert!(read_stl(b"garbage").is_err());
    }

    /// COLLADA with `<unit meter>`, and OBJ, give the vertices in metres; broken files are
    /// errors.
    #[test]
    fn collada_and_obj_vertices() {
        let dae = r##"<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit meter="0.001" name="millimeter"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="12">0 0 0 100 0 0 0 100 0 0 0 100</float_array>
      <technique_common><accessor source="#pa" count="4" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="4"><input semantic="VERTEX" source="#v" offset="0"/><p>0 2 1 0 1 3 0 3 2 1 2 3</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>"##;
        let v = read_vertices(dae.as_bytes(), "dae", Path::new("t.dae")).unwrap();
        let max = |k: usize| v.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
        let min_z = v.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
        // 100 mm edges: in metres.
        assert!((max(0) - 0.1).abs() < 1e-7 && min_z.abs() < 1e-12 && (max(2) - 0.1).abs() < 1e-7, "{v:?}");
        let obj = "mtllib absent.mtl\nv 0 0 0\nv 0.5 0 0\nv 0 0.5 0\nv 0 0 0.5\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
        let v = read_vertices(obj.as_bytes(), "obj", Path::new("t.obj")).unwrap();
        assert!(v.len() >= 4, "{v:?}");
        assert!(v.iter().any(|p| *p == [0.5, 0.0, 0.0]) && v.iter().any(|p| *p == [0.0, 0.0, 0.5]), "{v:?}");
        assert!(read_vertices(b"<COLLADA", "dae", Path::new("t.dae")).is_err());
        assert!(read_vertices(b"v 0 0 0\nf 1 2 3\n", "obj", Path::new("t.obj")).is_err());
    }

    #[test]
    fn package_paths() {
        let c = candidates("package://pkg/meshes/a.stl", None, &[PathBuf::from("/m")]);
        assert_eq!(c, vec![PathBuf::from("/m/pkg/meshes/a.stl"), PathBuf::from("/m/meshes/a.stl")]);
        assert!(candidates("package://pkg/a.stl", None, &[]).is_empty());
    }
}
