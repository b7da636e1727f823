//! Helpers shared by the program's end-to-end tests.

use std::path::Path;
use std::time::Duration;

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
