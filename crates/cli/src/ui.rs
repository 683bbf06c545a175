//! What the commands share for talking to the terminal: standard output that reports a closed
//! pipe or a full disk as an error instead of panicking, progress bars, and the escaping of text
//! that did not come from us (LLM answers, prompts echoed back) before it reaches a terminal.

use std::fmt;
use std::io::Write;

use indicatif::{ProgressBar, ProgressStyle};

/// Standard output was closed by its reader (`tacstyle inspect | head -1`): not a failure of the
/// command, so `main` exits quietly.
#[derive(Debug)]
pub struct StdoutClosed;

impl fmt::Display for StdoutClosed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("standard output was closed")
    }
}

impl std::error::Error for StdoutClosed {}

/// Writes one line to standard output.
pub fn out_line(args: fmt::Arguments<'_>) -> anyhow::Result<()> {
    write_out(args, true)
}

/// Writes text to standard output as it is (no newline added).
pub fn out_text(text: &str) -> anyhow::Result<()> {
    write_out(format_args!("{text}"), false)
}

fn write_out(args: fmt::Arguments<'_>, newline: bool) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    let r = out
        .write_fmt(args)
        .and_then(|()| if newline { out.write_all(b"\n") } else { Ok(()) })
        .and_then(|()| out.flush());
    match r {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(StdoutClosed.into()),
        Err(e) => Err(anyhow::anyhow!("cannot write to standard output: {e}")),
    }
}

/// `println!` that returns an error (`?`) instead of panicking when standard output fails.
macro_rules! outln {
    () => {
        $crate::ui::out_line(format_args!(""))?
    };
    ($($t:tt)*) => {
        $crate::ui::out_line(format_args!($($t)*))?
    };
}
pub(crate) use outln;

/// A progress bar on standard error (indicatif hides it when that is not a terminal).
pub fn progress(total: usize, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(total as u64);
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix(what.to_string());
    bar
}

/// Text from outside (an LLM's answer, a prompt) made safe for a terminal: control characters
/// (escape sequences, bells, carriage returns) are shown as `\u{..}` escapes, so nothing it holds
/// can retitle the window, clear the screen or hide earlier output. Newlines and tabs stay.
pub fn untrusted(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if c.is_control() && c != '\n' && c != '\t' {
            out.push_str(&format!("\\u{{{:x}}}", c as u32));
        } else {
            out.push(c);
        }
    }
    out
}

/// An error and its causes on one line, each cause once: a cause whose text the message above it
/// already ends with (an I/O error shown in its file's message) is not repeated.
pub fn error_chain(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.ends_with(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escape_sequences_are_shown_not_run() {
        let s = untrusted("a\x1b]0;owned\x07\x1b[2Jb\r\nc\u{9b}d");
        assert_eq!(s, "a\\u{1b}]0;owned\\u{7}\\u{1b}[2Jb\\u{d}\nc\\u{9b}d");
        assert!(!s.chars().any(|c| c.is_control() && c != '\n'));
        assert_eq!(untrusted("press firmly — 0.5\tok"), "press firmly — 0.5\tok");
    }

    #[test]
    fn an_io_cause_already_in_the_message_is_said_once() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "No such file or directory");
        let e = anyhow::Error::new(data::DataError::Io { path: "/x/info.json".into(), source: io });
        assert_eq!(error_chain(&e), "/x/info.json: No such file or directory");
        let e = anyhow::anyhow!("inner").context("outer");
        assert_eq!(error_chain(&e), "outer: inner");
    }
}
