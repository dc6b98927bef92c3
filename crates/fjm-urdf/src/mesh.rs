//! Mesh files named by `<mesh filename>`: where to look for them (reading them is
//! `fjm_collision::mesh`'s job).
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolution() {
        assert!(candidates("package://pkg/a.stl", None, &[]).is_empty());
        assert!(resolve("package://pkg/a.stl", None, &[]).unwrap_err().contains("no mesh search path"));
        assert!(resolve("/nonexistent/a.stl", None, &[]).unwrap_err().contains("/nonexistent/a.stl"));
        assert_eq!(candidates("file:///m/a.stl", None, &[]), [PathBuf::from("/m/a.stl")]);
    }
}
