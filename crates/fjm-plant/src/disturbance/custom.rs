//! A program's own disturbance kinds: the [`UserTerm`] trait and [`CustomTerm`], a
//! `Term::Custom` as read and, once built, the term it evaluates.

use std::sync::Arc;

use super::term::EvalContext;

/// A disturbance or fault term written outside fjm: its value for one joint, a function of
/// time and state ([`EvalContext`]), in the channel's unit (N·m on the link side, motor N·m
/// on the motor side).
///
/// `eval` runs inside the plant's right-hand side, at every integrator stage: it must not
/// allocate, lock or block, and should be cheap. Terms are `f64` only, like the built-in
/// ones: the right-hand side adds their value as a constant ([`crate::FjmModel::rhs_generic`]
/// takes the evaluated torques as `f64`), and linearization ([`crate::linearize`](mod@crate::linearize),
/// [`crate::linearize_exact`], the pre-run check) is of the **nominal plant without
/// disturbances** — no term, built-in or yours, enters a Jacobian.
///
/// ```
/// use fjm_plant::{EvalContext, StateRef, Term, UserTerm};
/// /// Viscous friction on the link, `c · q̇_i` (for the `link_uncertainty` channel, Δf).
/// #[derive(Debug)]
/// struct Viscous { c: f64 }
/// impl UserTerm for Viscous {
///     fn eval(&self, ctx: &EvalContext<'_>, joint: usize) -> f64 {
///         self.c * StateRef::split(ctx.x, ctx.reduction.len()).qd[joint]
///     }
///     fn uses_tracking_error(&self) -> bool { false }
/// }
/// let t = Term::custom("viscous", Viscous { c: 0.5 });
/// let x = [0.1, 10.0, 2.0, 200.0]; // one joint: q, θm, q̇, θ̇m
/// assert_eq!(t.eval(&EvalContext::new(0.0, &x, None, &[0.01]), 0), 1.0);
/// ```
pub trait UserTerm: Send + Sync + std::fmt::Debug + 'static {
    /// The term's value for joint `joint` (0-based, `< n`). Must not allocate.
    fn eval(&self, ctx: &EvalContext<'_>, joint: usize) -> f64;

    /// True if `eval` reads the tracking error ([`EvalContext::x_hat`] or the error norms):
    /// the runner then samples the reference at the integrator's stage times; otherwise those
    /// fields hold `x` (`x_des = 0`). Default `true` (always correct); return `false` for a
    /// term of `t` and `x` only to skip that work.
    fn uses_tracking_error(&self) -> bool {
        true
    }
}

/// A [`Term::Custom`](super::Term::Custom): the kind's name and table as written (what serializes back, so sweeps
/// and the summary's scenario echo keep it) and, once built, the [`UserTerm`] that is
/// evaluated. A term read from a file is not built until the program that registered its
/// kind builds it (`fjm_sim::Registry`); [`Term::check`](super::Term::check) refuses an unbuilt term.
#[derive(Clone)]
pub struct CustomTerm {
    pub(super) kind: String,
    table: toml::Table,
    pub(super) term: Option<Arc<dyn UserTerm>>,
}

impl CustomTerm {
    /// A term as read: its kind and the other keys of its table, not built.
    pub fn new(kind: impl Into<String>, table: toml::Table) -> Self {
        Self { kind: kind.into(), table, term: None }
    }

    /// The kind name.
    pub fn kind(&self) -> &str {
        &self.kind
    }

    /// The table without `kind`, as written.
    pub fn table(&self) -> &toml::Table {
        &self.table
    }

    /// The table with `kind` (what a scenario file says).
    pub fn to_table(&self) -> toml::Table {
        let mut t = toml::Table::new();
        t.insert("kind".into(), toml::Value::String(self.kind.clone()));
        t.extend(self.table.iter().map(|(k, v)| (k.clone(), v.clone())));
        t
    }

    /// The built term, if any.
    pub fn term(&self) -> Option<&Arc<dyn UserTerm>> {
        self.term.as_ref()
    }

    /// Sets the built term (what a registry does with the term it read from `table`).
    pub fn set_term(&mut self, term: Arc<dyn UserTerm>) {
        self.term = Some(term);
    }

    /// The value for joint `joint`.
    ///
    /// # Panics
    /// If the term is not built ([`Term::check`](super::Term::check) refuses it first).
    #[inline]
    pub(super) fn eval(&self, ctx: &EvalContext<'_>, joint: usize) -> f64 {
        match &self.term {
            Some(t) => t.eval(ctx, joint),
            None => panic!("{}", self.unbuilt()),
        }
    }

    pub(super) fn unbuilt(&self) -> String {
        format!(
            "disturbance term kind `{}` is not built: it is neither built in nor built by a registry that knows it (fjm_sim::Registry::with_term)",
            self.kind
        )
    }
}

impl std::fmt::Debug for CustomTerm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CustomTerm").field("kind", &self.kind).field("table", &self.table).field("term", &self.term).finish()
    }
}

/// Equal kind and table (the built term is what the table describes).
impl PartialEq for CustomTerm {
    fn eq(&self, other: &Self) -> bool {
        self.kind == other.kind && self.table == other.table
    }
}
