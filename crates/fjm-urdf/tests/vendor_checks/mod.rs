//! Checks shared by `vendor.rs` (committed files) and `vendor_sweep.rs` (the installed package).

use std::path::Path;

use fjm_testkit::checks::consistent_dynamics;
use fjm_urdf::{load_urdf, load_urdf_with, LoadOptions, MimicMode};

/// A fixed-base arm with `nb` movable joints, `mimics` of them mimic joints, `gears` joints with
/// a gear-ratio hint: loaded by default (mimics follow their leader, nv = nb − mimics) and with
/// every mimic joint independent (one warning each), consistent dynamics both ways.
pub fn check_arm(path: &Path, rel: &str, nb: usize, mimics: usize, gears: usize) {
    // Default: mimic joints follow their leader, nv = nb − mimics.
    let r = load_urdf(path).unwrap_or_else(|e| panic!("{rel}: {e}"));
    assert_eq!((r.model.nb(), r.model.nv()), (nb, nb - mimics), "{rel}: nb, nv");
    assert_eq!(r.joints.len(), nb, "{rel}: joint infos");
    assert_eq!(r.joints.iter().filter(|j| j.mimic.is_some()).count(), mimics, "{rel}: mimic infos");
    assert_eq!(r.drive_hints.len(), nb - mimics, "{rel}: drive hints");
    assert!(!r.warnings.iter().any(|w| w.contains("mimics")), "{rel}: {:?}", r.warnings);
    assert_eq!(r.drive_hints.iter().filter(|h| h.gear_ratio.is_some()).count(), gears, "{rel}: gear hints");
    assert!(r.model.moving_mass() > 0.0, "{rel}");
    consistent_dynamics(&r.model, rel);
    // Opt-in: every mimic joint independent, one warning each.
    let options = LoadOptions { mimic: MimicMode::Independent, ..LoadOptions::default() };
    let r = load_urdf_with(path, options).unwrap_or_else(|e| panic!("{rel}: {e}"));
    assert_eq!(r.model.nv(), nb, "{rel}: nv independent");
    assert_eq!(r.drive_hints.len(), nb, "{rel}: drive hints independent");
    let n_mimic = r.warnings.iter().filter(|w| w.contains("mimics")).count();
    assert_eq!(n_mimic, mimics, "{rel}: mimic warnings {:?}", r.warnings);
    consistent_dynamics(&r.model, rel);
}
