//! Progress of long work on stderr: a bar on a terminal; elsewhere (a job under nohup or a
//! scheduler, a pipe) a plain line every 10 s and one at the end, so a log shows it moving.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::Instant;

/// Seconds between two plain progress lines.
const LINE_EVERY_S: f64 = 10.0;

/// A bar of `total` steps labelled `what`.
fn bar(total: u64, what: &str) -> ProgressBar {
    let style = ProgressStyle::with_template(&format!(
        "{what:>12} {{bar:30}} {{pos}}/{{len}} {{elapsed_precise}} (eta {{eta}}) {{msg}}"
    ))
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    ProgressBar::new(total).with_style(style)
}

/// Progress counted in `what` (episodes, houses).
pub struct Progress {
    what: String,
    bar: Option<ProgressBar>,
    plain: Mutex<Plain>,
}

struct Plain {
    started: Instant,
    last_line: Option<Instant>,
    message: String,
    done: usize,
    total: usize,
    /// The count at the first report: work a resumed job had already done is not this
    /// process's rate.
    first: Option<usize>,
}

impl Progress {
    /// Progress in `what`: a bar where stderr is a terminal, plain lines otherwise.
    pub fn new(what: &str) -> Progress {
        let tty = std::io::stderr().is_terminal();
        Progress {
            what: what.to_owned(),
            bar: tty.then(|| bar(0, what)),
            plain: Mutex::new(Plain {
                started: Instant::now(),
                last_line: None,
                message: String::new(),
                done: 0,
                total: 0,
                first: None,
            }),
        }
    }

    /// `done` of `total`.
    pub fn update(&self, done: usize, total: usize) {
        let mut p = self.plain.lock().unwrap_or_else(|e| e.into_inner());
        let first = p.first.is_none();
        if first {
            (p.first, p.started) = (Some(done), Instant::now());
        }
        if let Some(bar) = &self.bar {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
            if first {
                bar.reset_eta();
            }
            return;
        }
        (p.done, p.total) = (done, total);
        let due = p
            .last_line
            .is_none_or(|t| t.elapsed().as_secs_f64() >= LINE_EVERY_S);
        if due || (done == total && total > 0) {
            p.last_line = Some(Instant::now());
            eprintln!("{}", line(&self.what, &p));
        }
    }

    /// A note shown beside the count (the stage, the loss).
    pub fn message(&self, message: String) {
        match &self.bar {
            Some(bar) => bar.set_message(message),
            None => self.plain.lock().unwrap_or_else(|e| e.into_inner()).message = message,
        }
    }

    /// Clears the bar (a plain log keeps its last line).
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// `episodes: 120/1839 (6.5%), 48 s elapsed, 2.5/s, eta 688 s`.
fn line(what: &str, p: &Plain) -> String {
    let secs = p.started.elapsed().as_secs_f64();
    // A tenth of a second in, a rate says nothing yet.
    let rate = if secs >= 0.1 {
        p.done.saturating_sub(p.first.unwrap_or(0)) as f64 / secs
    } else {
        0.0
    };
    let eta = if rate > 0.0 {
        format!("{:.0} s", p.total.saturating_sub(p.done) as f64 / rate)
    } else {
        "unknown".to_owned()
    };
    let pct = 100.0 * p.done as f64 / (p.total.max(1) as f64);
    let note = if p.message.is_empty() {
        String::new()
    } else {
        format!(" ({})", p.message)
    };
    format!(
        "{what}: {}/{} ({pct:.1}%){note}, {secs:.0} s elapsed, {rate:.1}/s, eta {eta}",
        p.done, p.total
    )
}

/// One [`Progress`] per stage of a job of several stages (collect, epochs, validations): a
/// report from a new stage finishes the last stage's bar and starts the next.
pub struct StageBars<S> {
    current: Mutex<Option<(S, Progress)>>,
}

impl<S: PartialEq + Copy> StageBars<S> {
    pub fn new() -> StageBars<S> {
        StageBars {
            current: Mutex::new(None),
        }
    }

    /// `done` of `total` `unit`s of `stage`, with a note beside the bar (a loss, say).
    pub fn show(&self, stage: S, unit: &str, note: String, done: usize, total: usize) {
        let mut current = self.current.lock().unwrap_or_else(|e| e.into_inner());
        if current.as_ref().map(|(s, _)| *s) != Some(stage) {
            if let Some((_, old)) = current.take() {
                old.finish();
            }
            *current = Some((stage, Progress::new(unit)));
        }
        if let Some((_, bar)) = current.as_ref() {
            bar.message(note);
            bar.update(done, total);
        }
    }

    /// Finishes the last stage's bar.
    pub fn finish(&self) {
        if let Some((_, bar)) = self
            .current
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take()
        {
            bar.finish();
        }
    }
}

/// The test hook `SASRA_TEST_ABORT_AT=<stage key>:<n>` (`train1:3`, `pretrain1:2`): the
/// stage and count at which [`abort_if`] aborts the process.
pub fn abort_hook() -> Option<(String, usize)> {
    let v = std::env::var("SASRA_TEST_ABORT_AT").ok()?;
    let (stage, n) = v.split_once(':')?;
    Some((stage.to_owned(), n.parse().ok()?))
}

/// Aborts the process (as kill -9 would, with no clean-up) when the hook names `key` and
/// `done` has reached its count.
pub fn abort_if(hook: &Option<(String, usize)>, key: &str, done: usize) {
    if let Some((stage, n)) = hook {
        if stage == key && done == *n {
            eprintln!("SASRA_TEST_ABORT_AT={stage}:{n}: aborting");
            std::process::abort();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn a_resumed_job_is_timed_on_its_own_work() {
        let p = Plain {
            started: Instant::now() - Duration::from_secs(10),
            last_line: None,
            message: String::new(),
            done: 110,
            total: 120,
            first: Some(100),
        };
        let text = line("episodes", &p);
        assert!(text.starts_with("episodes: 110/120 (91.7%)"), "{text}");
        assert!(text.contains(", 1.0/s, eta 10 s"), "{text}");
    }
}
