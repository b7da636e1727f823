//! Scripts: timed pointer and key events for repeatable demos and tests. A script is a JSON-lines
//! file, one event per line, at non-decreasing simulated times `t` (s, counted from the
//! simulation's time when the window opens); pixel coordinates are the window's. Events reach the
//! viewer exactly as a person's would (a person's own pointer and keys are ignored meanwhile), and
//! the simulation waits at each event's time until the viewer has handled it, so the same script
//! gives the same particles. While the simulation is paused, the next event plays once as much
//! wall time has passed as simulated time lay ahead of it.
//!
//! ```text
//! {"t": 0.5, "event": "move", "x": 640, "y": 300}
//! {"t": 0.5, "event": "press", "button": "left", "shift": true}
//! {"t": 0.6, "event": "move", "x": 660, "y": 280}
//! {"t": 1.0, "event": "release", "button": "left"}
//! {"t": 1.0, "event": "wheel", "lines": 2}
//! {"t": 1.5, "event": "key", "key": "space"}
//! {"t": 2.0, "event": "quit"}
//! ```

use crate::error::{Result, ViewError};
use serde::Deserialize;
use std::path::Path;

/// A mouse button.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Button {
    /// Pulls the water (pushes with shift; grabs a collider with ctrl).
    Left,
    /// Orbits the camera (tilts a grabbed collider with ctrl).
    Right,
    /// Pans the camera.
    Middle,
}

/// One scripted input.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case", deny_unknown_fields)]
pub enum Action {
    /// The pointer moves to (x, y) pixels.
    Move {
        /// Pixels from the left.
        x: f32,
        /// Pixels from the top.
        y: f32,
    },
    /// A button goes down at the pointer.
    Press {
        /// Which.
        button: Button,
        /// Shift held (push instead of pull).
        #[serde(default)]
        shift: bool,
        /// Ctrl held (grab a collider).
        #[serde(default)]
        ctrl: bool,
    },
    /// A button comes up.
    Release {
        /// Which.
        button: Button,
    },
    /// The wheel turns by `lines` notches (positive away from the user).
    Wheel {
        /// Notches.
        lines: f32,
    },
    /// A key is pressed: `space`, `.`, `r`, `s`, `c`, `f1`, `escape`.
    Key {
        /// The key's name.
        key: String,
    },
    /// The window closes.
    Quit,
}

/// An action at a simulated time.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    /// Simulated time, s.
    pub t: f64,
    /// What happens.
    pub action: Action,
}

/// The keys a script may press.
pub const KEYS: [&str; 7] = ["space", ".", "r", "s", "c", "f1", "escape"];

/// A parsed script: its events in time order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Script {
    /// The events, at non-decreasing times.
    pub events: Vec<Event>,
}

impl Script {
    /// Reads a script file; the error names the line and what is wrong.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| ViewError::Script {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
        Self::parse(&text).map_err(|message| ViewError::Script {
            path: path.to_owned(),
            message,
        })
    }

    /// Parses JSON lines (blank lines and lines starting with `#` are skipped).
    pub fn parse(text: &str) -> std::result::Result<Self, String> {
        let mut events: Vec<Event> = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let at = |m: String| format!("line {}: {m}", i + 1);
            let (t, action) = event(line).map_err(at)?;
            if !(t.is_finite() && t >= 0.0) {
                return Err(at(format!("t must be a finite time ≥ 0 s, got {t}")));
            }
            if let Some(last) = events.last()
                && t < last.t
            {
                return Err(at(format!(
                    "t = {t} s comes before the previous event's {} s: events must be in time order",
                    last.t
                )));
            }
            check(&action).map_err(at)?;
            events.push(Event { t, action });
        }
        Ok(Self { events })
    }
}

/// One line's time and action.
fn event(line: &str) -> std::result::Result<(f64, Action), String> {
    let mut value: serde_json::Value = serde_json::from_str(line).map_err(|e| e.to_string())?;
    let t = value
        .as_object_mut()
        .ok_or("an event is a JSON object")?
        .remove("t")
        .ok_or("every event needs its simulated time t (s)")?;
    let t = t
        .as_f64()
        .ok_or(format!("t must be a number of seconds, got {t}"))?;
    let action = Action::deserialize(value).map_err(|e| e.to_string())?;
    Ok((t, action))
}

fn check(action: &Action) -> std::result::Result<(), String> {
    match action {
        Action::Move { x, y } if !(x.is_finite() && y.is_finite()) => {
            Err(format!("x and y must be finite pixels, got {x}, {y}"))
        }
        Action::Wheel { lines } if !lines.is_finite() => {
            Err(format!("lines must be finite, got {lines}"))
        }
        Action::Key { key } if !KEYS.contains(&key.as_str()) => Err(format!(
            "unknown key {key:?}; a script may press {}",
            KEYS.join(", ")
        )),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_script_parses_in_order() {
        let s = Script::parse(
            "# a drag\n{\"t\":0.5,\"event\":\"move\",\"x\":10,\"y\":20}\n\n\
             {\"t\":0.5,\"event\":\"press\",\"button\":\"left\",\"shift\":true}\n\
             {\"t\":1,\"event\":\"quit\"}",
        )
        .unwrap();
        assert_eq!(s.events.len(), 3);
        assert_eq!(
            s.events[1].action,
            Action::Press {
                button: Button::Left,
                shift: true,
                ctrl: false
            }
        );
    }

    #[test]
    fn bad_lines_name_their_line() {
        let late = Script::parse("{\"t\":1,\"event\":\"quit\"}\n{\"t\":0.5,\"event\":\"quit\"}");
        assert!(
            late.unwrap_err()
                .starts_with("line 2: t = 0.5 s comes before")
        );
        let key = Script::parse("{\"t\":1,\"event\":\"key\",\"key\":\"x\"}").unwrap_err();
        assert!(key.contains("unknown key \"x\""), "{key}");
        let typo = Script::parse("{\"t\":1,\"event\":\"mve\",\"x\":1,\"y\":2}").unwrap_err();
        assert!(typo.starts_with("line 1:"), "{typo}");
        let nan = Script::parse("{\"t\":-1,\"event\":\"quit\"}").unwrap_err();
        assert!(nan.contains("t must be"), "{nan}");
    }
}
