//! The run's progress line on stderr: elapsed time, a bar of finished steps and the step under
//! way, redrawn in place when stderr is a terminal and never written otherwise.
//!
//! A few lines of its own rather than a progress-bar crate: the first `cargo xtask
//! reproduce-paper` compiles whatever the report needs, and a terminal library with its
//! dependencies was about a twentieth of that build for one line of text.

use std::io::{IsTerminal, Write};
use std::time::Instant;

/// Width of the bar, in characters.
const WIDTH: usize = 30;

/// A progress line of `len` steps.
#[derive(Debug)]
pub(super) struct Progress {
    /// Whether anything is drawn (stderr is a terminal and the caller asked for it).
    shown: bool,
    len: u64,
    pos: u64,
    message: String,
    start: Instant,
}

impl Progress {
    /// A line of `len` steps, drawn only if `show` and stderr is a terminal.
    pub(super) fn new(show: bool, len: u64) -> Self {
        Self {
            shown: show && std::io::stderr().is_terminal(),
            len,
            pos: 0,
            message: String::new(),
            start: Instant::now(),
        }
    }

    /// Says what is under way.
    pub(super) fn set_message(&mut self, message: &str) {
        message.clone_into(&mut self.message);
        self.draw();
    }

    /// One more step done.
    pub(super) fn inc(&mut self) {
        self.pos = (self.pos + 1).min(self.len);
        self.draw();
    }

    /// Erases the line.
    pub(super) fn finish_and_clear(&mut self) {
        if self.shown {
            let mut err = std::io::stderr().lock();
            // A failed write to the terminal only loses the progress line.
            let _ = write!(err, "\r\x1b[2K");
            let _ = err.flush();
        }
    }

    fn draw(&self) {
        if self.shown {
            let line = self.line(self.start.elapsed().as_secs());
            let mut err = std::io::stderr().lock();
            let _ = write!(err, "\r\x1b[2K{line}");
            let _ = err.flush();
        }
    }

    /// The text of the line after `seconds`.
    fn line(&self, seconds: u64) -> String {
        // No steps at all is a full bar.
        let filled = (self.pos * WIDTH as u64)
            .checked_div(self.len)
            .map_or(WIDTH, |f| usize::try_from(f).unwrap_or(WIDTH));
        let bar: String = (0..WIDTH)
            .map(|i| match i.cmp(&filled) {
                std::cmp::Ordering::Less => '=',
                std::cmp::Ordering::Equal => '>',
                std::cmp::Ordering::Greater => ' ',
            })
            .collect();
        format!(
            "{:>4} [{bar}] {}/{} {}",
            format!("{seconds}s"),
            self.pos,
            self.len,
            self.message
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_line_fills_with_the_steps_done() {
        let mut p = Progress::new(false, 10);
        p.set_message("Table I");
        assert_eq!(
            p.line(3),
            format!("  3s [>{}] 0/10 Table I", " ".repeat(29))
        );
        for _ in 0..5 {
            p.inc();
        }
        assert_eq!(
            p.line(42),
            format!(" 42s [{}>{}] 5/10 Table I", "=".repeat(15), " ".repeat(14))
        );
        for _ in 0..7 {
            p.inc();
        }
        assert_eq!(
            p.line(100),
            format!("100s [{}] 10/10 Table I", "=".repeat(30))
        );
    }
}
