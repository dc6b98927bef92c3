//! Paths into the repository and the committed vendor fixtures.
//!
//! `tests/fixtures/example-robot-data/` holds the few files of the PyPI package
//! `example-robot-data` the default tests read, in the package's own layout (its
//! `robots/<description>/...` paths, licences and upstream notes included; version and source in
//! its `README.md`). The tests read them from there and fail when a file is missing: they never
//! skip. The full installed package is needed only by the optional wider sweeps (tests named
//! `sweep_*`, `#[ignore]`d, run with `--ignored`), found by [`installed_example_robot_data`].

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository root.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().expect("repository root")
}

/// `rel` under the repository root (e.g. `robots/planar2/planar2.urdf`), which must exist.
pub fn repo_file(rel: &str) -> PathBuf {
    let p = repo().join(rel);
    assert!(p.exists(), "{} is missing from the repository", p.display());
    p
}

/// `rel` under the repository root as a string argument.
pub fn repo_arg(rel: &str) -> String {
    repo_file(rel).display().to_string()
}

/// The shipped `robots/<name>/<name>.urdf`.
pub fn robot_urdf(name: &str) -> PathBuf {
    repo_file(&format!("robots/{name}/{name}.urdf"))
}

/// The shipped `robots/<name>/<name>.drives.toml`.
pub fn robot_drives(name: &str) -> PathBuf {
    repo_file(&format!("robots/{name}/{name}.drives.toml"))
}

/// The directory that holds the committed `example-robot-data/` subset: the search path for
/// its `package://example-robot-data/...` mesh URLs.
pub fn vendor_share() -> PathBuf {
    repo_file("tests/fixtures")
}

/// The committed copy of example-robot-data's `robots/` directory.
pub fn example_robot_data() -> PathBuf {
    repo_file("tests/fixtures/example-robot-data/robots")
}

/// The committed copy of `robots/<rel>` of example-robot-data (e.g.
/// `ur_description/urdf/ur5_robot.urdf`); panics naming the file when it is not committed.
pub fn example_robot_data_file(rel: &str) -> PathBuf {
    let p = example_robot_data().join(rel);
    assert!(
        p.is_file(),
        "{} is not in the committed example-robot-data subset (tests/fixtures/example-robot-data/README.md lists it)",
        p.display()
    );
    p
}

/// The installed PyPI package's `share/example-robot-data/robots` directory, for the optional
/// wider sweeps only: `FJM_EXAMPLE_ROBOT_DATA` (that directory, or a prefix holding it), else
/// asked from `python3` (`site-packages/cmeel.prefix`). Panics with the install command when
/// neither finds it (a sweep that was asked for never passes without its data).
pub fn installed_example_robot_data() -> PathBuf {
    const SUBDIR: &str = "share/example-robot-data/robots";
    let found = if let Ok(d) = std::env::var("FJM_EXAMPLE_ROBOT_DATA") {
        let d = PathBuf::from(d);
        [d.clone(), d.join("robots"), d.join(SUBDIR), d.join("example-robot-data/robots")]
            .into_iter()
            .find(|p| p.join("ur_description").is_dir())
    } else {
        Command::new("python3")
            .args(["-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"])
            .output()
            .ok()
            .map(|o| PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()).join("cmeel.prefix").join(SUBDIR))
            .filter(|d| d.join("ur_description").is_dir())
    };
    found.unwrap_or_else(|| {
        panic!(
            "this wider sweep needs the PyPI package example-robot-data: `python3 -m pip install example-robot-data`, \
             or set FJM_EXAMPLE_ROBOT_DATA to its robots directory"
        )
    })
}
