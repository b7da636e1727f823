//! Helpers shared by the program's end-to-end tests.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

/// Runs the program with `args` to the end.
pub fn sphfluid(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sphfluid"))
        .args(args)
        .output()
        .expect("the program runs")
}

/// An empty directory for one test, named after the test file and `name`.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "sphfluid-{}-{}-{name}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Waits until `path` exists (a run under way has written its first frame), at most 30 s
/// however slow the machine, then `settle` more so that the run is past its first frame.
pub fn wait_for(path: &Path, settle: Duration) {
    for _ in 0..600 {
        if path.exists() {
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(settle);
}
