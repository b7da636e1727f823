//! `--stats`: one JSON line per drawn frame, and a `widgets` line whenever the panel's named
//! fields move (so that a test can click them).

use crate::error::{Result, io};
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// One drawn frame.
#[derive(Debug, Serialize)]
pub(crate) struct FrameLine {
    pub frame: u64,
    /// Wall time since the window opened, s.
    pub wall_s: f64,
    /// When the frame was presented, s since the Unix epoch (to line it up with outside events).
    pub unix_s: f64,
    /// CPU time to build and submit the frame, ms.
    pub draw_ms: f32,
    pub sim_time: f64,
    /// Steps taken since the previous frame.
    pub steps: u64,
    pub rtf: f32,
    pub particles: usize,
    pub mean_density_error: f32,
    pub paused: bool,
    pub interaction: Option<[f32; 3]>,
    pub interaction_radius: Option<f32>,
    pub grabbed: Option<usize>,
    pub error: Option<String>,
    /// When the window last took a pointer button press, s since the Unix epoch: the input
    /// latency counts the frames from there.
    pub pressed_unix_s: Option<f64>,
}

pub(crate) struct Stats {
    path: PathBuf,
    file: std::io::BufWriter<std::fs::File>,
    widgets: BTreeMap<String, [f32; 4]>,
}

impl Stats {
    pub fn create(path: &Path) -> Result<Self> {
        let file = std::fs::File::create(path).map_err(io(path))?;
        Ok(Self {
            path: path.to_owned(),
            file: std::io::BufWriter::new(file),
            widgets: BTreeMap::new(),
        })
    }

    pub fn frame(&mut self, line: &FrameLine, widgets: &BTreeMap<String, [f32; 4]>) -> Result<()> {
        if widgets != &self.widgets {
            self.widgets = widgets.clone();
            self.write(&serde_json::json!({ "widgets": widgets }))?;
        }
        self.write(line)
    }

    fn write(&mut self, value: &impl Serialize) -> Result<()> {
        let json = serde_json::to_string(value).map_err(|e| io(&self.path)(e.into()))?;
        writeln!(self.file, "{json}")
            .and_then(|()| self.file.flush())
            .map_err(io(&self.path))
    }
}
