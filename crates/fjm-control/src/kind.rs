//! The built-in controller kinds and their preset names: plain names, below the specs that
//! give each kind its gains ([`spec`](crate::spec)) and the errors that list them.

/// The built-in controller kinds: the one list that scenario files, presets, error messages
/// and the CLI's help are made from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ControllerKind {
    /// The RAFSMC ([`Rafsmc`](crate::Rafsmc)).
    Rafsmc,
    /// Boundary-layer SMC ([`BlSmc`](crate::BlSmc)).
    BlSmc,
    /// PD + feedforward ([`PdGravity`](crate::PdGravity)).
    Pd,
    /// Composite control ([`Composite`](crate::Composite)).
    Composite,
}

impl ControllerKind {
    /// Every built-in kind.
    pub const ALL: [ControllerKind; 4] = [ControllerKind::Rafsmc, ControllerKind::BlSmc, ControllerKind::Pd, ControllerKind::Composite];

    /// Its `kind = "…"` name.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Rafsmc => "rafsmc",
            ControllerKind::BlSmc => "bl_smc",
            ControllerKind::Pd => "pd",
            ControllerKind::Composite => "composite",
        }
    }

    /// The kind of a name, if built in.
    pub fn from_name(name: &str) -> Option<ControllerKind> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The named presets of this kind besides its own name: `rafsmc_paper` (the paper's
    /// choices as printed) for RAFSMC.
    pub fn extra_presets(self) -> &'static [&'static str] {
        match self {
            ControllerKind::Rafsmc => &["rafsmc_paper"],
            _ => &[],
        }
    }
}

/// The preset names, in order: each kind of [`ControllerKind::ALL`] followed by its
/// [`ControllerKind::extra_presets`] (`rafsmc, rafsmc_paper, bl_smc, pd, composite`).
pub fn preset_names() -> Vec<&'static str> {
    ControllerKind::ALL.iter().flat_map(|k| std::iter::once(k.name()).chain(k.extra_presets().iter().copied())).collect()
}
