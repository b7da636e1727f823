//! How much memory a scene may take, against what the machine has.

use crate::problems::{Problems, show_count};

/// Heap a fluid particle takes at most, bytes: its fields, the step's workspace, its
/// neighbour lists at `h = 2d` and its share of the grid (measured: 287 B with Tait and the
/// projection, 946 B with DFSPH and boundary particles, `tests/million.rs`).
pub const BYTES_PER_PARTICLE: f64 = 1024.0;

/// Heap a boundary particle takes, bytes: its sample, placed and sorted copies and its grid.
pub const BYTES_PER_SAMPLE: f64 = 128.0;

/// The machine's physical memory in bytes, where the platform tells (Linux's `/proc/meminfo`).
pub fn physical_memory() -> Option<f64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// Refuses a scene that could hold `fluid` particles and `samples` boundary particles in more
/// memory than the machine has: it would fail to allocate, or be killed, part way through.
pub(crate) fn check(fluid: f64, samples: f64, p: &mut Problems) {
    let Some(memory) = physical_memory() else {
        return;
    };
    let need = fluid * BYTES_PER_PARTICLE + samples * BYTES_PER_SAMPLE;
    if need > memory {
        p.push(
            "max_particles",
            format!(
                "the scene may come to hold {} fluid particles (its blocks, and its emitters up \
                 to max_particles) and {} boundary particles, about {:.1} GB, more than this \
                 machine's {:.1} GB: lower max_particles or the emitters' max_particles, or \
                 coarsen the spacing",
                show_count(fluid),
                show_count(samples),
                need / 1e9,
                memory / 1e9
            ),
        );
    }
}
