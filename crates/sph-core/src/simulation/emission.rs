//! Emitter state between steps: how far the jet has advanced and how much budget is left.

use crate::math::Vec3;
use crate::scene::Emitter;
use serde::{Deserialize, Serialize};

/// How far an emitter has got, as a checkpoint keeps it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmitterProgress {
    /// Distance the jet has advanced since its last layer, m, in `[0, d)`.
    pub travel: f32,
    /// Particles emitted so far.
    pub emitted: usize,
    /// Layers emitted so far.
    pub layers: u64,
}

#[derive(Clone, Debug)]
pub(crate) struct EmitterState {
    emitter: Emitter,
    axis: Vec3,
    spacing: f32,
    progress: EmitterProgress,
}

impl EmitterState {
    pub fn new(emitter: Emitter, spacing: f32) -> Self {
        Self {
            axis: emitter.direction.normalize(),
            emitter,
            spacing,
            progress: EmitterProgress::default(),
        }
    }

    pub fn progress(&self) -> EmitterProgress {
        self.progress
    }

    /// Whether `p` is a state this emitter can be in.
    pub fn can_be(&self, p: &EmitterProgress) -> bool {
        (0.0..self.spacing).contains(&p.travel) && p.emitted <= self.emitter.max_particles
    }

    /// Particles it may still emit.
    pub fn remaining(&self) -> usize {
        self.emitter
            .max_particles
            .saturating_sub(self.progress.emitted)
    }

    pub fn restore(&mut self, progress: EmitterProgress) {
        self.progress = progress;
    }

    /// Appends the particles of the layers the jet has pushed out during the step that ended at
    /// `time` (s) after `dt` (s), at most `room` of them. A site closer than half a spacing to a
    /// particle of `existing` or of an earlier site is skipped: the water in front of a
    /// submerged or blocked nozzle holds its layer back rather than let it land on top.
    pub fn emit(
        &mut self,
        time: f64,
        dt: f32,
        room: usize,
        existing: &[Vec3],
        x: &mut Vec<Vec3>,
        v: &mut Vec<Vec3>,
    ) {
        let e = &self.emitter;
        let open =
            time > e.start as f64 && e.stop.is_none_or(|stop| time - (dt as f64) < stop as f64);
        if !open {
            return;
        }
        let p = &mut self.progress;
        p.travel += e.speed * dt;
        let velocity = self.axis * e.speed;
        let mut room = room.min(e.max_particles.saturating_sub(p.emitted));
        let gap2 = (0.5 * self.spacing).powi(2);
        let reach = e.radius + self.spacing;
        while p.travel >= self.spacing && room > 0 {
            p.travel -= self.spacing;
            let centre = e.origin + self.axis * p.travel;
            let near: Vec<Vec3> = existing
                .iter()
                .chain(x.iter())
                .copied()
                .filter(|q| q.distance_squared(centre) < reach * reach)
                .collect();
            for offset in e.layer(self.spacing, p.layers) {
                let site = centre + offset;
                if room == 0 || near.iter().any(|q| q.distance_squared(site) < gap2) {
                    continue;
                }
                x.push(site);
                v.push(velocity);
                p.emitted += 1;
                room -= 1;
            }
            p.layers += 1;
        }
        p.travel = p.travel.min(self.spacing * (1.0 - f32::EPSILON));
    }
}
