//! How a viewer window is opened: its size, and the hooks that make it testable without a person.

use crate::error::{Result, ViewError};
use crate::panel::RenderMode;
use crate::script::Script;
use std::path::PathBuf;

/// The viewer's options.
#[derive(Clone, Debug)]
pub struct ViewOptions {
    /// The window's title.
    pub title: String,
    /// Inner width in physical pixels, 64 to 8192.
    pub width: u32,
    /// Inner height in physical pixels, 64 to 8192.
    pub height: u32,
    /// Close after this many drawn frames (at least 1); none keeps the window until it is closed.
    pub frames: Option<u64>,
    /// Write every drawn frame, read back from the swapchain, as `frame_NNNNN.png` here.
    pub record: Option<PathBuf>,
    /// Timed pointer and key events, replayed at their simulated times.
    pub script: Option<Script>,
    /// Write one JSON line per drawn frame here (draw time, steps, real-time factor, ...).
    pub stats: Option<PathBuf>,
    /// Save the simulation's checkpoint (JSON) here when the window closes.
    pub save_on_exit: Option<PathBuf>,
    /// Where the S (screenshot) and C (checkpoint) keys write their files.
    pub output_dir: PathBuf,
    /// Wait for the display's refresh before showing each frame.
    pub vsync: bool,
    /// How the fluid is drawn at first (the panel changes it).
    pub mode: RenderMode,
}

impl Default for ViewOptions {
    fn default() -> Self {
        Self {
            title: "sphfluid".into(),
            width: 1280,
            height: 720,
            frames: None,
            record: None,
            script: None,
            stats: None,
            save_on_exit: None,
            output_dir: PathBuf::from("."),
            vsync: true,
            mode: RenderMode::Splats,
        }
    }
}

/// The smallest and largest window side, pixels.
pub const SIDE: std::ops::RangeInclusive<u32> = 64..=8192;

impl ViewOptions {
    /// Checks every option; the error names it and its allowed range.
    pub fn validate(&self) -> Result<()> {
        for (name, side) in [("width", self.width), ("height", self.height)] {
            if !SIDE.contains(&side) {
                return Err(ViewError::InvalidOption(format!(
                    "{name} must be in {}..={} pixels, got {side}",
                    SIDE.start(),
                    SIDE.end()
                )));
            }
        }
        if self.frames == Some(0) {
            return Err(ViewError::InvalidOption(
                "frames must be at least 1 (leave it out to keep the window open)".into(),
            ));
        }
        Ok(())
    }
}
