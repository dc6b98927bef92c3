//! The finished collision model: shapes, pairs and obstacles, immutable once built.

use std::path::PathBuf;

use crate::obstacle::PlacedObstacle;
use crate::shape::LinkShape;
use crate::Obstacle;

/// How meshes are found.
#[derive(Clone, Debug, Default)]
pub struct CollisionOptions {
    /// Directories searched for `package://PKG/REST` (as `DIR/PKG/REST` and `DIR/REST`) and
    /// for relative file names (after the URDF's own directory).
    pub mesh_paths: Vec<PathBuf>,
}

/// Which two things a pair is: shape indices `a < b` into the link shapes, or a link shape
/// and an obstacle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Pair {
    /// Two link shapes (indices into [`CollisionModel::shape_link`]).
    SelfPair(usize, usize),
    /// A link shape and an obstacle (index into [`CollisionModel::obstacles`]).
    Obstacle(usize, usize),
}

/// The robot's collision shapes, the pairs to check and the obstacles. Immutable once built
/// (by [`crate::CollisionModelBuilder`], or [`CollisionModel::new`] for the defaults), so a
/// [`crate::CollisionWorkspace`] made from it always fits it.
#[derive(Clone)]
pub struct CollisionModel {
    pub(crate) shapes: Vec<LinkShape>,
    /// Self pairs: shape indices `a < b`.
    pub(crate) self_pairs: Vec<(usize, usize)>,
    pub(crate) obstacles: Vec<Obstacle>,
    pub(crate) placed: Vec<PlacedObstacle>,
    /// Link–obstacle pairs: (shape, obstacle).
    pub(crate) obstacle_pairs: Vec<(usize, usize)>,
    pub(crate) warnings: Vec<String>,
}

impl std::fmt::Debug for CollisionModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CollisionModel")
            .field("shapes", &self.shapes.iter().map(|s| s.link.as_str()).collect::<Vec<_>>())
            .field("self_pairs", &self.self_pairs.len())
            .field("obstacles", &self.obstacles)
            .finish()
    }
}

impl CollisionModel {
    /// The obstacles, in the order added.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// Number of link collision shapes.
    pub fn n_shapes(&self) -> usize {
        self.shapes.len()
    }

    /// The link of shape `s`.
    ///
    /// # Panics
    /// If `s ≥ n_shapes()`.
    pub fn shape_link(&self, s: usize) -> &str {
        &self.shapes[s].link
    }

    /// Number of pairs one check computes (self pairs and link–obstacle pairs).
    pub fn n_pairs(&self) -> usize {
        self.self_pairs.len() + self.obstacle_pairs.len()
    }

    /// Links with at least one collision shape, in document order, without repeats.
    pub fn links_with_shapes(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for s in &self.shapes {
            if !out.contains(&s.link.as_str()) {
                out.push(&s.link);
            }
        }
        out
    }

    /// What was accepted with a warning (a mesh not found or not readable: the link has no
    /// collision shape from it; an SRDF pair naming a link the robot lacks).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The two names of a pair (link, link) or (link, obstacle).
    ///
    /// # Panics
    /// If the pair is not one of this model's (an index out of range).
    pub fn pair_names(&self, p: Pair) -> (String, String) {
        match p {
            Pair::SelfPair(a, b) => (self.shapes[a].link.clone(), self.shapes[b].link.clone()),
            Pair::Obstacle(s, o) => (self.shapes[s].link.clone(), self.obstacles[o].name.clone()),
        }
    }
}
