//! A campaign's progress on stderr: indicatif's bar on a terminal, and
//! otherwise (a Slurm log, a pipe) one plain line at each tenth of the
//! work and at least every 30 s, so a batch job's log shows how far it got.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How often a plain line is written at the least.
const PLAIN_EVERY: Duration = Duration::from_secs(30);

/// The progress of `total` encounters, safe to advance from worker threads.
pub enum Progress {
    /// A terminal: the bar.
    Bar(indicatif::ProgressBar),
    /// Anything else: plain lines.
    Plain(Mutex<Plain>),
}

/// The state of plain progress lines.
pub struct Plain {
    name: String,
    total: u64,
    done: u64,
    start: Instant,
    last_line: Instant,
    last_tenth: u64,
}

impl Progress {
    /// Progress over `total` encounters of the campaign `name`.
    pub fn new(name: &str, total: u64) -> Self {
        if std::io::stderr().is_terminal() {
            let bar = indicatif::ProgressBar::new(total);
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} encounters, {per_sec}, ETA {eta}",
            ) {
                bar.set_style(style);
            }
            return Self::Bar(bar);
        }
        let now = Instant::now();
        Self::Plain(Mutex::new(Plain {
            name: name.to_owned(),
            total,
            done: 0,
            start: now,
            last_line: now,
            last_tenth: 0,
        }))
    }

    /// `n` more encounters done.
    pub fn inc(&self, n: u64) {
        match self {
            Self::Bar(b) => b.inc(n),
            Self::Plain(p) => {
                if let Ok(mut p) = p.lock() {
                    p.advance(n);
                }
            }
        }
    }

    /// The work is done: the bar goes.
    pub fn finish(&self) {
        if let Self::Bar(b) = self {
            b.finish_and_clear();
        }
    }
}

impl Plain {
    fn advance(&mut self, n: u64) {
        self.done = (self.done + n).min(self.total);
        let tenth = self.done * 10 / self.total.max(1);
        let now = Instant::now();
        if tenth > self.last_tenth || now - self.last_line >= PLAIN_EVERY {
            self.last_tenth = tenth;
            self.last_line = now;
            eprintln!("{}", self.line(now - self.start));
        }
    }

    /// `name: done/total encounters (p %), r/s, ETA s`.
    fn line(&self, elapsed: Duration) -> String {
        let secs = elapsed.as_secs_f64().max(1e-3);
        let rate = self.done as f64 / secs;
        let left = self.total - self.done;
        let eta = if rate > 0.0 {
            format!("{:.0} s", left as f64 / rate)
        } else {
            "-".into()
        };
        format!(
            "{}: {}/{} encounters ({} %), {rate:.1}/s, ETA {eta}",
            self.name,
            self.done,
            self.total,
            self.done * 100 / self.total.max(1)
        )
    }
}
