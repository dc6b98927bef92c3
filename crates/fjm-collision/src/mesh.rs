//! The one mesh reader of the workspace: STL (binary and ASCII, read here in f64), COLLADA
//! (`.dae`) and Wavefront OBJ (read by the `mesh-loader` crate: every mesh of the file, with
//! the COLLADA `<unit meter>` applied, vertices in f32 as that crate stores them, a relative
//! rounding of ~6e-8). The format is chosen by the file extension, case-insensitively.
//! Collision uses the convex hull of the vertices (the URDF `scale` applied); the HTML
//! report draws the triangles ([`read_triangles`]). File names resolve by
//! [`fjm_urdf::mesh::candidates`].

use std::path::{Path, PathBuf};

use fjm_urdf::mesh::candidates;

use parry3d_f64::math::Vector;
use parry3d_f64::shape::SharedShape;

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
    let Some(format) = format_name(&ext) else {
        return Err(format!("at {} is not a mesh format fjm reads (STL, COLLADA .dae, OBJ)", path.display()));
    };
    let bytes = std::fs::read(path).map_err(|e| format!("cannot be read at {}: {e}", path.display()))?;
    let pts = read_vertices(&bytes, &ext, path).map_err(|e| format!("at {} is not a valid {format} file: {e}", path.display()))?;
    let pts: Vec<Vector> = pts.iter().map(|p| Vector::new(p[0] * scale[0], p[1] * scale[1], p[2] * scale[2])).collect();
    SharedShape::convex_hull(&pts).ok_or_else(|| format!("at {} has a degenerate convex hull", path.display()))
}

/// A mesh format fjm reads, from a lower-case file extension: its display name.
pub fn format_name(ext: &str) -> Option<&'static str> {
    match ext {
        "stl" => Some("STL"),
        "dae" => Some("COLLADA"),
        "obj" => Some("OBJ"),
        _ => None,
    }
}

/// The triangles of a mesh file of format `ext` (`stl`, `dae` or `obj`, lower case): three
/// vertices each (STL in file order; COLLADA and OBJ every mesh of the file, faces as listed).
///
/// # Errors
/// A sentence saying what is wrong (size, syntax, a face index out of range, a non-finite
/// vertex, no triangle).
pub fn read_triangles(bytes: &[u8], ext: &str, path: &Path) -> Result<Vec<[[f64; 3]; 3]>, String> {
    let scene = match ext {
        "stl" => return read_stl(bytes),
        "dae" => mesh_loader::collada::from_slice(bytes),
        // Materials (`mtllib`) are not needed for geometry: not read.
        "obj" => mesh_loader::obj::from_slice::<Vec<u8>, _>(bytes, Some(path), |_| Err(std::io::Error::other("not read"))),
        _ => return Err(format!("unknown mesh format `{ext}`")),
    }
    .map_err(|e| e.to_string())?;
    let mut tris = Vec::new();
    for m in &scene.meshes {
        for face in &m.faces {
            let mut t = [[0.0; 3]; 3];
            for (corner, &i) in t.iter_mut().zip(face) {
                let v = m.vertices.get(i as usize).ok_or_else(|| format!("face index {i} out of range ({} vertices)", m.vertices.len()))?;
                *corner = v.map(f64::from);
            }
            tris.push(t);
        }
    }
    checked(tris)
}

/// The vertices of a mesh file of format `ext` (`stl`, `dae` or `obj`, lower case).
pub(crate) fn read_vertices(bytes: &[u8], ext: &str, path: &Path) -> Result<Vec<[f64; 3]>, String> {
    let scene = match ext {
        "stl" => return finite(read_stl(bytes)?.into_iter().flatten().collect()),
        "dae" => mesh_loader::collada::from_slice(bytes),
        // Materials (`mtllib`) are not needed for collision: not read.
        "obj" => mesh_loader::obj::from_slice::<Vec<u8>, _>(bytes, Some(path), |_| Err(std::io::Error::other("not read"))),
        _ => return Err(format!("unknown mesh format `{ext}`")),
    }
    .map_err(|e| e.to_string())?;
    finite(scene.meshes.iter().flat_map(|m| m.vertices.iter().map(|v| v.map(f64::from))).collect())
}

/// The triangles of an STL file (binary, or ASCII starting with `solid`), in file order.
///
/// # Errors
/// As [`read_triangles`].
pub fn read_stl(bytes: &[u8]) -> Result<Vec<[[f64; 3]; 3]>, String> {
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if n.checked_mul(50).and_then(|b| b.checked_add(84)) == Some(bytes.len()) {
            let f = |o: usize| f64::from(f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]));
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
            let v: Vec<f64> =
                it.map(|t| t.parse::<f64>().map_err(|_| format!("bad vertex `{}`", line.trim()))).collect::<Result<_, _>>()?;
            let [x, y, z] = v[..] else { return Err(format!("bad vertex `{}`", line.trim())) };
            verts.push([x, y, z]);
        }
    }
    if verts.len() % 3 != 0 {
        return Err(format!("{} vertices, not a whole number of triangles", verts.len()));
    }
    checked(verts.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

fn checked(tris: Vec<[[f64; 3]; 3]>) -> Result<Vec<[[f64; 3]; 3]>, String> {
    if tris.is_empty() {
        return Err("no triangle".into());
    }
    if tris.iter().flatten().flatten().any(|x| !x.is_finite()) {
        return Err("a vertex is not finite".into());
    }
    Ok(tris)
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
        assert_eq!(read_stl(ascii.as_bytes()).unwrap().len(), 2);
        assert_eq!(read_vertices(ascii.as_bytes(), "stl", Path::new("t.stl")).unwrap().len(), 6);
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
        assert_eq!(p.len(), 2);
        assert_eq!(p[1][0], [0.0, 0.0, 1.0]);
        assert!(read_stl(b"garbage").is_err());
        assert!(read_stl(b"solid x\nvertex 0 0 0\nendsolid").is_err());
        assert!(read_stl(b"solid x\nvertex 0 0 nan\nvertex 0 0 0\nvertex 0 0 0\n").is_err());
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
        assert!(v.contains(&[0.5, 0.0, 0.0]) && v.contains(&[0.0, 0.0, 0.5]), "{v:?}");
        let t = read_triangles(dae.as_bytes(), "dae", Path::new("t.dae")).unwrap();
        assert_eq!(t.len(), 4);
        assert!(t.iter().flatten().all(|p| p.iter().all(|&x| (-1e-12..=0.1 + 1e-7).contains(&x))), "{t:?}");
        assert_eq!(read_triangles(obj.as_bytes(), "obj", Path::new("t.obj")).unwrap().len(), 4);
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
