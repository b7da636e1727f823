//! Checkpoints: everything a simulation needs to go on exactly where it was, as plain data
//! (serde), so that a long run can be saved and resumed with the same result. A checkpoint
//! carries the hash of its scene and is checked like a scene when it is loaded: a file edited
//! by hand or cut short is refused with the field that is wrong, never resumed into nonsense.

use super::emission::EmitterProgress;
use super::{Diagnostics, Simulation};
use crate::error::{FieldError, FieldErrors, Result, SphError};
use crate::math::{Pose, Vec3};
use crate::problems::{ABSURD, show64};
use crate::scene::Scene;
use glam::Quat;
use serde::{Deserialize, Serialize};

/// The latest simulated time a checkpoint may hold, s (a century).
pub const MAX_TIME: f64 = 3.2e9;

/// One collider's motion state: pose (translation m, rotation as a quaternion x y z w) and
/// velocities (m/s, rad/s), kept exactly rather than re-derived.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ColliderState {
    translation: Vec3,
    rotation: [f32; 4],
    velocity: Vec3,
    angular_velocity: Vec3,
}

/// A simulation's state. Densities, pressures and scratch are recomputed each step, so they
/// are not kept; DFSPH's warm start is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    scene: Scene,
    /// [`Scene::hash`] of `scene` when it was saved.
    scene_hash: String,
    time: f64,
    positions: Vec<Vec3>,
    velocities: Vec<Vec3>,
    ids: Vec<u32>,
    next_id: u32,
    colliders: Vec<ColliderState>,
    emitters: Vec<EmitterProgress>,
    diagnostics: Diagnostics,
    /// DFSPH's density-solve pressure per particle (Pa), its next step's warm start.
    warm_start: Vec<f32>,
}

impl Checkpoint {
    /// Simulated time in seconds.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The scene the checkpointed simulation runs.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The hash of the scene recorded when the checkpoint was made ([`Scene::hash`]).
    pub fn scene_hash(&self) -> &str {
        &self.scene_hash
    }
}

impl Simulation {
    /// The state to resume from with [`Simulation::from_checkpoint`].
    pub fn checkpoint(&self) -> Checkpoint {
        let colliders = (0..self.boundary.len())
            .map(|i| {
                let pose = self.boundary.pose(i);
                let (velocity, angular_velocity) = self.boundary.velocities(i);
                ColliderState {
                    translation: pose.translation,
                    rotation: pose.rotation.to_array(),
                    velocity,
                    angular_velocity,
                }
            })
            .collect();
        Checkpoint {
            scene_hash: self.scene.hash(),
            scene: self.scene.clone(),
            time: self.time,
            positions: self.positions.clone(),
            velocities: self.velocities.clone(),
            ids: self.ids.clone(),
            next_id: self.next_id,
            colliders,
            emitters: self.emitters.iter().map(|e| e.progress()).collect(),
            diagnostics: self.diagnostics,
            warm_start: self.warm_start.clone(),
        }
    }

    /// Goes on from this state with `scene`'s settings (solver, viscosity, surface tension,
    /// gravity, time stepping, interaction, emitters' timing): a viewer's panel or a script
    /// changing a setting between steps. The scene is validated as a scene file is, and must
    /// keep the fluid's resolution, the colliders and the emitters' count (a new simulation
    /// changes those); on error nothing changes.
    pub fn retune(&mut self, scene: Scene) -> Result<()> {
        let now = self.scene();
        let kept = [
            ("fluid", scene.resolution() == self.resolution),
            ("colliders", scene.colliders == now.colliders),
            ("boundary", scene.boundary == now.boundary),
            ("emitters", scene.emitters.len() == now.emitters.len()),
        ];
        if let Some(&(field, _)) = kept.iter().find(|(_, same)| !same) {
            return Err(SphError::argument(
                field,
                "retune keeps the fluid's resolution, the colliders, the boundary model and \
                 the number of emitters; build a new simulation to change them",
            ));
        }
        scene.validate()?;
        let mut c = self.checkpoint();
        c.scene_hash = scene.hash();
        c.scene = scene;
        // The particles are live, not read from a file: a collider pushed into the fluid may
        // hold some where a loaded checkpoint would be refused, and they are kept as they are.
        *self = Simulation::restore(c, false)?;
        Ok(())
    }

    /// The simulation a checkpoint holds; its next steps are those the saved one would have
    /// taken. Refuses, naming the field, a checkpoint whose scene was edited (its hash), whose
    /// arrays disagree, whose ids repeat or could run out, whose particles are non-finite, at
    /// one point or on the wrong side of a collider, or whose time is negative or past
    /// [`MAX_TIME`].
    pub fn from_checkpoint(c: Checkpoint) -> Result<Self> {
        Self::restore(c, true)
    }

    /// The simulation `c` holds; `check_particles` checks its particles as a file's are.
    fn restore(c: Checkpoint, check_particles: bool) -> Result<Self> {
        let hash = c.scene.hash();
        if hash != c.scene_hash {
            return Err(invalid(
                "checkpoint.scene",
                format!(
                    "does not match the hash recorded with it ({} recorded, {hash} now): the \
                     scene was edited after the checkpoint was made",
                    c.scene_hash
                ),
            ));
        }
        check_shapes(&c)?;
        let mut sim = Simulation::new(c.scene)?;
        for (i, s) in c.colliders.iter().enumerate() {
            // Exactly as saved: renormalising would change the last bits of the motion.
            let rotation = Quat::from_array(s.rotation);
            sim.boundary
                .set_pose(i, Pose::from_parts(s.translation, rotation));
            sim.boundary
                .set_velocities(i, s.velocity, s.angular_velocity);
        }
        for (k, (e, p)) in sim.emitters.iter_mut().zip(&c.emitters).enumerate() {
            if !e.can_be(p) {
                return Err(invalid(
                    format!("checkpoint.emitters[{k}]"),
                    "travel must be in [0, spacing) and emitted within the emitter's budget",
                ));
            }
            e.restore(*p);
        }
        if check_particles {
            check_ids(&c.ids, c.next_id, sim.id_budget())?;
            super::check_all("checkpoint.positions", &c.positions)?;
            super::check_all("checkpoint.velocities", &c.velocities)?;
            super::coincident::check_distinct(
                "checkpoint.positions",
                &[],
                &c.positions,
                sim.coincident_distance(),
            )?;
            sim.check_sides("checkpoint.positions", &c.positions)?;
        }
        let n = c.positions.len();
        sim.positions = c.positions;
        sim.velocities = c.velocities;
        sim.densities = vec![sim.resolution.rest_density; n];
        sim.pressures = vec![0.0; n];
        sim.warm_start = if c.warm_start.is_empty() {
            vec![0.0; n]
        } else {
            c.warm_start
        };
        sim.ids = c.ids;
        sim.next_id = c.next_id;
        sim.time = c.time;
        sim.diagnostics = c.diagnostics;
        sim.diagnostics.particles = n;
        sim.refresh_densities();
        Ok(sim)
    }
}

fn invalid(field: impl Into<String>, message: impl Into<String>) -> SphError {
    SphError::InvalidCheckpoint(FieldErrors(vec![FieldError {
        field: field.into(),
        message: message.into(),
    }]))
}

/// The lengths, the time, the collider rotations and the warm start.
fn check_shapes(c: &Checkpoint) -> Result<()> {
    let n = c.positions.len();
    if c.velocities.len() != n || c.ids.len() != n {
        return Err(invalid(
            "checkpoint.positions",
            format!(
                "the particle arrays disagree: {n} positions, {} velocities, {} ids; each \
                 particle needs one of each",
                c.velocities.len(),
                c.ids.len()
            ),
        ));
    }
    let lengths = [
        ("colliders", c.colliders.len(), c.scene.colliders.len()),
        ("emitters", c.emitters.len(), c.scene.emitters.len()),
    ];
    for (name, len, want) in lengths {
        if len != want {
            return Err(invalid(
                format!("checkpoint.{name}"),
                format!("holds {len} entries where the scene has {want}"),
            ));
        }
    }
    if !(c.time.is_finite() && (0.0..=MAX_TIME).contains(&c.time)) {
        return Err(invalid(
            "checkpoint.time",
            format!(
                "must be a finite number in [0, {MAX_TIME:e}] s, got {}",
                show64(c.time)
            ),
        ));
    }
    for (i, s) in c.colliders.iter().enumerate() {
        let q = Quat::from_array(s.rotation);
        let motion = [s.translation, s.velocity, s.angular_velocity];
        let finite = motion
            .iter()
            .all(|v| v.is_finite() && v.abs().max_element() <= ABSURD);
        if !(finite && q.is_finite() && (q.length() - 1.0).abs() < 1e-3) {
            return Err(invalid(
                format!("checkpoint.colliders[{i}]"),
                "needs a unit rotation quaternion and finite motion within ±1e12",
            ));
        }
    }
    if !(c.warm_start.is_empty() || c.warm_start.len() == n)
        || !c.warm_start.iter().all(|p| p.is_finite())
    {
        return Err(invalid(
            "checkpoint.warm_start",
            format!("must be empty or hold {n} finite pressures"),
        ));
    }
    Ok(())
}

/// Ids must be distinct and below `next_id`, and `next_id` must leave room for the ids the
/// emitters may still hand out (`budget`).
fn check_ids(ids: &[u32], next_id: u32, budget: u64) -> Result<()> {
    if let Some(id) = ids.iter().find(|&&id| id >= next_id) {
        return Err(invalid(
            "checkpoint.ids",
            format!("id {id} is not below next_id = {next_id}"),
        ));
    }
    let mut sorted = ids.to_vec();
    sorted.sort_unstable();
    if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
        return Err(invalid(
            "checkpoint.ids",
            format!("id {} belongs to two particles", w[0]),
        ));
    }
    if u64::from(next_id) + budget > u64::from(u32::MAX) {
        return Err(invalid(
            "checkpoint.next_id",
            format!(
                "{next_id} leaves no room for the {budget} ids the emitters may still hand out \
                 (ids are 32-bit)"
            ),
        ));
    }
    Ok(())
}
