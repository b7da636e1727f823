//! Pointer and keys to camera moves and simulation commands, the same for a person's input and a
//! script's: left-drag pulls (shift pushes, ctrl grabs a collider), the wheel while pulling
//! changes the radius, right-drag orbits (ctrl tilts the grabbed collider), middle-drag pans, the
//! wheel zooms.

use crate::orbit::Orbit;
use crate::script::Button;
use crate::stepper::Command;
use glam::Vec2;

/// The interaction radius changes by this factor per wheel notch.
const RADIUS_STEP: f32 = 1.1;
/// Radians of tilt per pixel dragged.
const TILT: f32 = 0.005;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Left {
    Fluid,
    Collider,
}

/// What a key does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum KeyAction {
    TogglePause,
    Step,
    Reset,
    Screenshot,
    Checkpoint,
    Help,
    Quit,
}

impl KeyAction {
    /// The action of a key named as in scripts (`space`, `.`, `r`, `s`, `c`, `f1`, `escape`).
    pub fn of(name: &str) -> Option<Self> {
        Some(match name {
            "space" | " " => Self::TogglePause,
            "." => Self::Step,
            "r" | "R" => Self::Reset,
            "s" | "S" => Self::Screenshot,
            "c" | "C" => Self::Checkpoint,
            "f1" => Self::Help,
            "escape" => Self::Quit,
            _ => return None,
        })
    }
}

/// The pointer's state between events.
#[derive(Debug, Default)]
pub(crate) struct Controls {
    pub cursor: Vec2,
    left: Option<Left>,
    right: bool,
    middle: bool,
    tilt: Option<f32>,
    tilt_from: f32,
}

impl Controls {
    /// Whether a drag of the scene is under way (the panel then keeps out of it).
    pub fn dragging(&self) -> bool {
        self.left.is_some() || self.right || self.middle
    }

    pub fn press(
        &mut self,
        button: Button,
        shift: bool,
        ctrl: bool,
        orbit: &Orbit,
        size: Vec2,
    ) -> Option<Command> {
        let ray = orbit.ray(self.cursor, size);
        match button {
            Button::Left if ctrl => {
                self.left = Some(Left::Collider);
                Some(Command::Grab { ray })
            }
            Button::Left => {
                self.left = Some(Left::Fluid);
                Some(Command::Pull { ray, push: shift })
            }
            Button::Right if ctrl && self.left == Some(Left::Collider) => {
                self.tilt = Some(0.0);
                self.tilt_from = self.cursor.x;
                None
            }
            Button::Right => {
                self.right = true;
                None
            }
            Button::Middle => {
                self.middle = true;
                None
            }
        }
    }

    pub fn release(&mut self, button: Button) -> Option<Command> {
        match button {
            Button::Left => match self.left.take() {
                Some(Left::Fluid) => Some(Command::Release),
                Some(Left::Collider) => {
                    self.tilt = None;
                    Some(Command::Drop)
                }
                None => None,
            },
            Button::Right => {
                self.right = false;
                self.tilt = None;
                None
            }
            Button::Middle => {
                self.middle = false;
                None
            }
        }
    }

    /// The pointer moved to `to` pixels.
    pub fn moved(&mut self, to: Vec2, orbit: &mut Orbit, size: Vec2) -> Option<Command> {
        let delta = to - self.cursor;
        self.cursor = to;
        if self.right && self.tilt.is_none() {
            orbit.turn(delta);
        }
        if self.middle {
            orbit.pan(delta, size.y);
        }
        if let Some(angle) = &mut self.tilt {
            *angle = (to.x - self.tilt_from) * TILT;
            return Some(Command::Tilt { angle: *angle });
        }
        let ray = orbit.ray(to, size);
        match self.left {
            Some(Left::Fluid) => Some(Command::Drag { ray }),
            Some(Left::Collider) => Some(Command::MoveGrabbed { ray }),
            None => None,
        }
    }

    /// The wheel turned `lines` notches: the pull's radius while pulling, else the zoom.
    pub fn wheel(&mut self, lines: f32, orbit: &mut Orbit) -> Option<Command> {
        if self.left == Some(Left::Fluid) {
            return Some(Command::Radius(RADIUS_STEP.powf(lines)));
        }
        orbit.zoom(lines);
        None
    }
}
