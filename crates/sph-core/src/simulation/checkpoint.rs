//! Checkpoints: everything a simulation needs to go on exactly where it was, as plain data
//! (serde), so that a long run can be saved and resumed with the same result.

use super::{Diagnostics, Simulation};
use crate::error::{Result, SphError};
use crate::math::{Pose, Vec3};
use crate::scene::Scene;
use glam::Quat;
use serde::{Deserialize, Serialize};

/// One collider's motion state: pose (translation m, rotation as a quaternion x y z w) and
/// velocities (m/s, rad/s), kept exactly rather than re-derived.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct ColliderState {
    translation: Vec3,
    rotation: [f32; 4],
    velocity: Vec3,
    angular_velocity: Vec3,
}

/// A simulation's state. Densities, pressures and scratch are recomputed each step, so they
/// are not kept; DFSPH's warm start is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    scene: Scene,
    time: f64,
    positions: Vec<Vec3>,
    velocities: Vec<Vec3>,
    ids: Vec<u32>,
    next_id: u32,
    colliders: Vec<ColliderState>,
    /// Each emitter's distance travelled since its last layer (m) and particles emitted.
    emitters: Vec<(f32, usize)>,
    diagnostics: Diagnostics,
    /// DFSPH's density-solve pressure per particle (Pa), its next step's warm start.
    #[serde(default)]
    warm_start: Vec<f32>,
}

impl Checkpoint {
    /// Simulated time in seconds.
    pub fn time(&self) -> f64 {
        self.time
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

    /// The simulation a checkpoint holds; its next steps are those the saved one would have
    /// taken. Fails if the checkpoint is inconsistent (edited by hand, or truncated).
    pub fn from_checkpoint(c: Checkpoint) -> Result<Self> {
        let n = c.positions.len();
        let consistent = c.velocities.len() == n
            && c.ids.len() == n
            && c.colliders.len() == c.scene.colliders.len()
            && c.emitters.len() == c.scene.emitters.len()
            && c.time.is_finite()
            && c.colliders.iter().all(|s| {
                let q = Quat::from_array(s.rotation);
                q.is_finite() && (q.length() - 1.0).abs() < 1e-3
            })
            && c.ids.iter().all(|&id| id < c.next_id)
            && (c.warm_start.is_empty() || c.warm_start.len() == n)
            && c.warm_start.iter().all(|p| p.is_finite());
        if !consistent {
            return Err(SphError::argument(
                "checkpoint",
                "its arrays, colliders and emitters do not match each other or its scene",
            ));
        }
        let mut sim = Simulation::new(c.scene)?;
        super::check_all("checkpoint.positions", &c.positions)?;
        super::check_all("checkpoint.velocities", &c.velocities)?;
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
        for (i, s) in c.colliders.iter().enumerate() {
            // Exactly as saved: renormalising would change the last bits of the motion.
            let rotation = Quat::from_array(s.rotation);
            sim.boundary
                .set_pose(i, Pose::from_parts(s.translation, rotation));
            sim.boundary
                .set_velocities(i, s.velocity, s.angular_velocity);
        }
        for (e, &(travel, emitted)) in sim.emitters.iter_mut().zip(&c.emitters) {
            e.restore(travel, emitted);
        }
        sim.diagnostics = c.diagnostics;
        Ok(sim)
    }
}
