//! Every file the repository ships that fjm reads is read by this test, the way a user's
//! command reads it: each URDF loads (and its collision shapes build), each SRDF applies to its
//! URDF, each drive file loads against its URDF, each scenario loads and builds its run, each
//! mesh (STL, OBJ, COLLADA) has triangles, each JSON fixture parses. A file of a kind this test
//! does not know fails it, so a new format cannot be shipped unread.

use std::path::{Path, PathBuf};

use fjm::collision::{CollisionModelBuilder, CollisionOptions};
use fjm::plant::load_drive_file;
use fjm::sim::LoadedScenario;
use fjm::urdf::{load_urdf, load_urdf_with, DriveHint, LoadOptions};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every file under `dir`, skipping build output, hidden directories and caches.
fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let p = e.path();
        if p.is_dir() {
            if !(name.starts_with('.') || name == "target" || name == "node_modules" || name == "__pycache__" || name == "out") {
                walk(&p, out);
            }
        } else {
            out.push(p);
        }
    }
}

fn ext(p: &Path) -> String {
    p.extension().map(|e| e.to_string_lossy().to_lowercase()).unwrap_or_default()
}

fn rel(p: &Path) -> String {
    p.strip_prefix(root()).unwrap_or(p).display().to_string()
}

/// The URDF beside a drive file or an SRDF (`robots/panda/panda.srdf` → `panda.urdf`).
fn sibling_urdf(p: &Path) -> PathBuf {
    let name = p.file_name().unwrap().to_string_lossy();
    let stem = name.split('.').next().unwrap();
    p.with_file_name(format!("{stem}.urdf"))
}

/// Vendor fixtures fjm refuses on purpose (crates/fjm-urdf/tests/vendor.rs): each must be
/// refused with this one-line reason, not load, and not panic.
const REFUSED: [(&str, &str); 2] = [
    ("tests/fixtures/example-robot-data/robots/romeo_description/urdf/romeo.urdf", "no mass and no inertia about its axis"),
    ("tests/fixtures/example-robot-data/robots/ur_description/urdf/ur3.urdf", "the robot has no links"),
];

/// Vendor fixtures that load only with `--repair-inertia` (physically impossible tensors).
const NEED_REPAIR: [&str; 1] = ["tests/fixtures/example-robot-data/robots/allegro_hand_description/urdf/allegro_right_hand.urdf"];

/// TOML files read by their own tools (cargo, pip/maturin, rustfmt), not by fjm.
const BUILD_TOML: [&str; 3] = ["Cargo.toml", "pyproject.toml", "rustfmt.toml"];

/// Files that are not input to fjm: sources, docs, licences, scripts, the report's assets.
const NOT_INPUT: [&str; 16] =
    ["rs", "md", "py", "pyi", "typed", "txt", "js", "css", "ttf", "png", "lock", "sh", "cpp", "svg", "html", "cfg"];

#[test]
fn every_shipped_file_fjm_reads_is_read() {
    let mut files = Vec::new();
    walk(&root(), &mut files);
    files.sort();
    let mesh_paths = vec![root().join("tests/fixtures/example-robot-data/robots")];
    let mut counts = std::collections::BTreeMap::<&str, usize>::new();
    let mut failures = Vec::new();
    for f in &files {
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        let r = rel(f);
        let result: Result<&str, String> = (|| match ext(f).as_str() {
            "urdf" => {
                if let Some((_, why)) = REFUSED.iter().find(|(p, _)| *p == r) {
                    let e = load_urdf(f).err().ok_or("loads, but is expected to be refused")?.to_string();
                    return if e.contains(why) && !e.contains('\n') {
                        Ok("URDF")
                    } else {
                        Err(format!("refused, but not for `{why}`: {e}"))
                    };
                }
                let options = LoadOptions { repair_inertia: NEED_REPAIR.contains(&r.as_str()), ..LoadOptions::default() };
                let robot = load_urdf_with(f, options).map_err(|e| e.to_string())?;
                CollisionModelBuilder::new(&robot, &CollisionOptions { mesh_paths: mesh_paths.clone() }).map_err(|e| e.to_string())?;
                Ok("URDF")
            }
            "srdf" => {
                let robot = load_urdf(&sibling_urdf(f)).map_err(|e| e.to_string())?;
                let mut b = CollisionModelBuilder::new(&robot, &CollisionOptions::default()).map_err(|e| e.to_string())?;
                let pairs = b.disable_srdf_file(f).map_err(|e| e.to_string())?;
                if pairs == 0 {
                    return Err("no <disable_collisions> pair".into());
                }
                Ok("SRDF")
            }
            "toml" if name.ends_with(".drives.toml") => {
                let robot = load_urdf(&sibling_urdf(f)).map_err(|e| e.to_string())?;
                let hints: Vec<DriveHint> = robot.drive_hints.to_vec();
                load_drive_file(f, robot.model.joint_names(), &hints).map_err(|e| e.to_string())?;
                Ok("drive file")
            }
            "toml" if r.starts_with("scenarios/") => {
                let sc = LoadedScenario::from_path(f).map_err(|e| e.to_string())?;
                sc.build().map_err(|e| e.to_string())?;
                Ok("scenario")
            }
            "toml" if BUILD_TOML.contains(&name.as_str()) => Ok("build manifest"),
            "stl" | "obj" | "dae" => {
                let bytes = std::fs::read(f).map_err(|e| e.to_string())?;
                let t = fjm::collision::mesh::read_triangles(&bytes, &ext(f), f)?;
                if t.is_empty() {
                    return Err("no triangles".into());
                }
                Ok("mesh")
            }
            "json" => {
                serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(f).map_err(|e| e.to_string())?)
                    .map_err(|e| e.to_string())?;
                Ok("JSON")
            }
            e if NOT_INPUT.contains(&e) || name.starts_with("LICENSE") || name.starts_with('.') || r.starts_with(".ci/") => Ok("other"),
            _ => Err("a file of a kind this test does not read: add it to tests/shipped_files.rs".into()),
        })();
        match result {
            Ok(kind) => *counts.entry(kind).or_default() += 1,
            Err(e) => failures.push(format!("{r}: {e}")),
        }
    }
    assert!(failures.is_empty(), "{} shipped files do not read:\n{}", failures.len(), failures.join("\n"));
    eprintln!("shipped files read: {counts:?}");
    // What the repository ships today (at least): a shrinking count means the walk missed files.
    for (kind, min) in [("URDF", 20), ("SRDF", 1), ("drive file", 12), ("scenario", 40), ("mesh", 10), ("JSON", 10)] {
        let n = counts.get(kind).copied().unwrap_or(0);
        assert!(n >= min, "{n} {kind} files read, expected at least {min}: {counts:?}");
    }
}
