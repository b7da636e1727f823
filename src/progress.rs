//! The progress bar of a run: frames, simulated time, particles, ETA; silent when standard
//! error is not a terminal or the user asked for quiet.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

pub fn bar(frames: u64, quiet: bool) -> ProgressBar {
    let bar = ProgressBar::new(frames);
    if quiet || !std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    let style = ProgressStyle::with_template(
        "{bar:30} frame {pos}/{len}  {msg}  elapsed {elapsed}, ETA {eta}",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}
