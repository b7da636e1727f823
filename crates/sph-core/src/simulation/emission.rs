//! Emitter state between steps: how far the jet has advanced and how much budget is left.

use crate::math::Vec3;
use crate::scene::Emitter;

#[derive(Clone, Debug)]
pub(crate) struct EmitterState {
    emitter: Emitter,
    axis: Vec3,
    layer: Vec<Vec3>,
    spacing: f32,
    travel: f32,
    emitted: usize,
}

impl EmitterState {
    pub fn new(emitter: Emitter, spacing: f32) -> Self {
        Self {
            axis: emitter.direction.normalize(),
            layer: emitter.layer(spacing),
            emitter,
            spacing,
            travel: 0.0,
            emitted: 0,
        }
    }

    /// Appends the particles of the layers the jet has pushed out during the step that ended at
    /// `time` (s) after `dt` (s), at most `room` of them.
    /// Distance travelled since the last layer (m) and particles emitted, for checkpoints.
    pub fn progress(&self) -> (f32, usize) {
        (self.travel, self.emitted)
    }

    pub fn restore(&mut self, travel: f32, emitted: usize) {
        self.travel = travel;
        self.emitted = emitted.min(self.emitter.max_particles);
    }

    pub fn emit(&mut self, time: f64, dt: f32, room: usize, x: &mut Vec<Vec3>, v: &mut Vec<Vec3>) {
        let e = &self.emitter;
        let open =
            time > e.start as f64 && e.stop.is_none_or(|stop| time - (dt as f64) < stop as f64);
        if !open {
            return;
        }
        self.travel += e.speed * dt;
        let velocity = self.axis * e.speed;
        let mut room = room.min(e.max_particles - self.emitted);
        while self.travel >= self.spacing && room > 0 {
            self.travel -= self.spacing;
            let centre = e.origin + self.axis * self.travel;
            let count = self.layer.len().min(room);
            x.extend(self.layer[..count].iter().map(|&o| centre + o));
            v.extend(std::iter::repeat_n(velocity, count));
            self.emitted += count;
            room -= count;
        }
    }
}
