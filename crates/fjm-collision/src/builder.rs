//! [`CollisionModelBuilder`]: the robot's shapes, then the choices (self-collision, disabled
//! pairs, SRDF, obstacles), then one immutable [`CollisionModel`].

use std::collections::HashSet;
use std::path::Path;

use fjm_dynamics::Transform;
use fjm_urdf::Robot;

use crate::obstacle::PlacedObstacle;
use crate::shape::{bound_of, capsule_of, make_shape, origin_pose, pose_of, LinkShape};
use crate::{srdf, CollisionError, CollisionModel, CollisionOptions, Obstacle};

/// Builds a [`CollisionModel`]: the collision shapes of a robot, which pairs to check and the
/// world obstacles.
///
/// ```
/// # use fjm_collision::{CollisionModelBuilder, CollisionOptions, Obstacle, ObstacleShape};
/// # let robot = fjm_urdf::load_urdf(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/panda/panda.urdf"))).unwrap();
/// let cm = CollisionModelBuilder::new(&robot, &CollisionOptions::default())?
///     .disable_pair("panda_link4", "panda_link6")?
///     .add_obstacle(Obstacle {
///         name: "floor".into(),
///         shape: ObstacleShape::Plane { normal: [0.0, 0.0, 1.0] },
///         xyz: [0.0; 3],
///         rpy: [0.0; 3],
///     })?
///     .build();
/// assert_eq!(cm.obstacles().len(), 1);
/// # Ok::<(), fjm_collision::CollisionError>(())
/// ```
#[derive(Clone)]
pub struct CollisionModelBuilder {
    shapes: Vec<LinkShape>,
    /// Every link name (the root, then the dynamics model's link frames).
    links: Vec<String>,
    /// Parent body of each body.
    parent: Vec<Option<usize>>,
    self_collision: bool,
    disabled: HashSet<(String, String)>,
    obstacles: Vec<Obstacle>,
    placed: Vec<PlacedObstacle>,
    warnings: Vec<String>,
}

impl std::fmt::Debug for CollisionModelBuilder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CollisionModelBuilder")
            .field("shapes", &self.shapes.len())
            .field("self_collision", &self.self_collision)
            .field("disabled", &self.disabled)
            .field("obstacles", &self.obstacles)
            .finish()
    }
}

impl CollisionModelBuilder {
    /// The collision shapes of `robot` (self-collision on, no pair disabled, no obstacles).
    /// Meshes that cannot be loaded become warnings ([`CollisionModel::warnings`]).
    ///
    /// # Errors
    /// None at present for the robot itself (the URDF was checked by the loader); the result
    /// type leaves room for stricter mesh policies.
    pub fn new(robot: &Robot, options: &CollisionOptions) -> Result<Self, CollisionError> {
        let model = &robot.model;
        let mut links = vec![model.root_link().to_string()];
        let mut body_of = vec![(None, Transform::identity())];
        for (name, body, x) in model.link_frames() {
            links.push(name.clone());
            body_of.push((*body, *x));
        }
        let base_dir = robot.source.as_deref().and_then(Path::parent).map(Path::to_path_buf);
        let mut warnings = Vec::new();
        let mut shapes = Vec::new();
        for c in &robot.collisions {
            let Some(k) = links.iter().position(|l| *l == c.link) else { continue };
            let (body, x) = body_of[k];
            let Some(shape) = make_shape(c, base_dir.as_deref(), &options.mesh_paths, &mut warnings) else { continue };
            let local = pose_of(&x) * origin_pose(&c.xyz, &c.rpy, &c.geometry);
            let bound = bound_of(&shape);
            let capsule = capsule_of(&shape);
            shapes.push(LinkShape { link: c.link.clone(), body, local, shape, bound, capsule });
        }
        let parent = (0..model.nb()).map(|i| model.parent(i)).collect();
        Ok(Self {
            shapes,
            links,
            parent,
            self_collision: true,
            disabled: HashSet::new(),
            obstacles: Vec::new(),
            placed: Vec::new(),
            warnings,
        })
    }

    /// Turns self-collision checking on or off (obstacles are always checked).
    pub fn self_collision(&mut self, on: bool) -> &mut Self {
        self.self_collision = on;
        self
    }

    /// Never checks the pair of links `a`, `b` (like SRDF `disable_collisions`).
    ///
    /// # Errors
    /// [`CollisionError::UnknownLink`] when a name is not a link of the robot.
    pub fn disable_pair(&mut self, a: &str, b: &str) -> Result<&mut Self, CollisionError> {
        if let Some(unknown) = [a, b].into_iter().find(|l| !self.is_link(l)) {
            return Err(CollisionError::UnknownLink { a: a.into(), b: b.into(), unknown: unknown.into() });
        }
        self.disabled.insert((a.to_string(), b.to_string()));
        Ok(self)
    }

    /// Disables the pairs of an SRDF's `<disable_collisions link1=".." link2=".."/>` elements
    /// (MoveIt's format) and returns how many. A pair naming a link this robot does not have
    /// is skipped with a warning ([`CollisionModel::warnings`]): SRDFs often cover a gripper
    /// or links cut from the URDF.
    ///
    /// # Errors
    /// [`CollisionError::Srdf`] for text that is not XML or an element without both links
    /// (nothing is disabled then).
    pub fn disable_srdf(&mut self, srdf: &str) -> Result<usize, CollisionError> {
        let pairs = srdf::disabled_pairs(srdf)?;
        let mut n = 0;
        for p in pairs {
            if let Some(unknown) = [&p.link1, &p.link2].into_iter().find(|l| !self.is_link(l)) {
                self.warnings.push(format!("SRDF <disable_collisions> (line {}): link `{unknown}` does not exist; ignored", p.line));
                continue;
            }
            self.disabled.insert((p.link1, p.link2));
            n += 1;
        }
        Ok(n)
    }

    /// [`CollisionModelBuilder::disable_srdf`] on the text of the file at `path`.
    ///
    /// # Errors
    /// [`CollisionError::SrdfRead`] when the file cannot be read; [`CollisionError::Srdf`]
    /// with the path as for `disable_srdf`.
    pub fn disable_srdf_file(&mut self, path: &Path) -> Result<usize, CollisionError> {
        let text =
            std::fs::read_to_string(path).map_err(|e| CollisionError::SrdfRead { path: path.to_path_buf(), message: e.to_string() })?;
        self.disable_srdf(&text).map_err(|e| match e {
            CollisionError::Srdf { message, .. } => CollisionError::Srdf { path: Some(path.to_path_buf()), message },
            e => e,
        })
    }

    /// Adds a world obstacle.
    ///
    /// # Errors
    /// [`CollisionError::BadObstacle`] for a size that is not positive and finite, a
    /// non-finite pose or a zero plane normal.
    pub fn add_obstacle(&mut self, o: Obstacle) -> Result<&mut Self, CollisionError> {
        self.placed.push(o.place()?);
        self.obstacles.push(o);
        Ok(self)
    }

    /// What was accepted with a warning so far.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    fn is_link(&self, l: &str) -> bool {
        self.links.iter().any(|x| x == l)
    }

    fn adjacent(&self, a: Option<usize>, b: Option<usize>) -> bool {
        a == b || a.is_some_and(|i| self.parent[i] == b) || b.is_some_and(|i| self.parent[i] == a)
    }

    fn is_disabled(&self, a: &str, b: &str) -> bool {
        self.disabled.contains(&(a.to_string(), b.to_string())) || self.disabled.contains(&(b.to_string(), a.to_string()))
    }

    /// The model: every pair of shapes on different, non-adjacent bodies that is not disabled
    /// (when self-collision is on), and every moving shape against every obstacle (the base
    /// does not move: its contact with an obstacle is a fact of the set-up).
    pub fn build(&self) -> CollisionModel {
        let mut self_pairs = Vec::new();
        if self.self_collision {
            for a in 0..self.shapes.len() {
                for b in a + 1..self.shapes.len() {
                    let (sa, sb) = (&self.shapes[a], &self.shapes[b]);
                    if !self.adjacent(sa.body, sb.body) && !self.is_disabled(&sa.link, &sb.link) {
                        self_pairs.push((a, b));
                    }
                }
            }
        }
        let mut obstacle_pairs = Vec::new();
        for o in 0..self.obstacles.len() {
            for (s, shape) in self.shapes.iter().enumerate() {
                if shape.body.is_some() {
                    obstacle_pairs.push((s, o));
                }
            }
        }
        CollisionModel {
            shapes: self.shapes.clone(),
            self_pairs,
            obstacles: self.obstacles.clone(),
            placed: self.placed.clone(),
            obstacle_pairs,
            warnings: self.warnings.clone(),
        }
    }
}

impl CollisionModel {
    /// The collision shapes of `robot` with the defaults: all pairs of non-adjacent bodies,
    /// self-collision on, no obstacles (the same as `CollisionModelBuilder::new(robot,
    /// options)?.build()`). Meshes that cannot be loaded become [`CollisionModel::warnings`].
    ///
    /// # Errors
    /// None at present for the robot itself (the URDF was checked by the loader); the result
    /// type leaves room for stricter mesh policies.
    pub fn new(robot: &fjm_urdf::Robot, options: &CollisionOptions) -> Result<Self, CollisionError> {
        Ok(CollisionModelBuilder::new(robot, options)?.build())
    }
}
