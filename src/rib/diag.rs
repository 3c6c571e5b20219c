//! Source locations and diagnostics. Every message the library produces is a value carrying a
//! [`Loc`]; only the CLI turns them into text and exit codes.

use std::collections::HashSet;
use std::fmt;
use std::sync::Arc;

/// A position in a RIB stream: file, 1-based line and column.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Loc {
    pub file: Arc<str>,
    pub line: u32,
    pub col: u32,
}

impl Loc {
    pub fn new(file: Arc<str>, line: u32, col: u32) -> Self {
        Loc { file, line, col }
    }
    /// A location for requests that do not come from a file (C API, internal).
    pub fn internal(what: &str) -> Self {
        Loc {
            file: Arc::from(what),
            line: 0,
            col: 0,
        }
    }
}

/// The location of a stream's last line that holds anything, for messages about how it
/// ended (a block left open).
pub fn end_loc(src: &[u8], file: &str) -> Loc {
    let body = src.trim_ascii_end();
    let line = count_newlines(body) as u32 + 1;
    Loc::new(file.into(), line, 1)
}

/// The number of `\n` bytes, counted a block of 255 at a time in a byte-wide sum (which
/// cannot overflow) that the compiler turns into vector compares: a whole file is
/// counted at the end of every parse.
pub(crate) fn count_newlines(bytes: &[u8]) -> usize {
    bytes
        .chunks(255)
        .map(|c| c.iter().fold(0u8, |n, &b| n + u8::from(b == b'\n')) as usize)
        .sum()
}

impl fmt::Display for Loc {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Line 0 means "the file as a whole" (it could not be read, or no line applies):
        // naming a line that does not exist would send the user looking for it.
        if self.line == 0 {
            write!(f, "{}", self.file)
        } else {
            write!(f, "{}:{}:{}", self.file, self.line, self.col)
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    Error,
    Warning,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    pub severity: Severity,
    pub loc: Loc,
    pub message: String,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let sev = match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        write!(f, "{}: {}: {}", self.loc, sev, self.message)
    }
}

/// What `ErrorHandler` asked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ErrorMode {
    #[default]
    Print,
    Ignore,
    Abort,
}

impl ErrorMode {
    /// The mode an `ErrorHandler` name asks for; `None` for a name it does not know.
    pub fn named(name: &str) -> Option<ErrorMode> {
        match name {
            "abort" => Some(ErrorMode::Abort),
            "ignore" => Some(ErrorMode::Ignore),
            "print" => Some(ErrorMode::Print),
            _ => None,
        }
    }
}

/// Collects diagnostics. Cheap to pass around as `&mut`; the CLI drains it.
#[derive(Debug, Default)]
pub struct Diagnostics {
    pub items: Vec<Diagnostic>,
    pub errors: usize,
    pub warnings: usize,
    pub mode: ErrorMode,
    /// Set once an error is reported under `ErrorHandler "abort"`; parsing stops.
    pub aborted: bool,
    warned_once: HashSet<String>,
    /// Hard cap so hostile input cannot grow the list without bound.
    pub max_items: usize,
}

/// A count of what `Diagnostics` held, to go back to.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Checkpoint {
    items: usize,
    errors: usize,
    warnings: usize,
    aborted: bool,
}

impl Diagnostics {
    pub fn new() -> Self {
        Diagnostics {
            max_items: 10_000,
            ..Default::default()
        }
    }

    pub fn error(&mut self, loc: &Loc, message: impl Into<String>) {
        self.errors += 1;
        if self.mode == ErrorMode::Abort {
            self.aborted = true;
        }
        if self.mode != ErrorMode::Ignore {
            self.push(Severity::Error, loc, message.into());
        }
    }

    pub fn warning(&mut self, loc: &Loc, message: impl Into<String>) {
        self.warnings += 1;
        if self.mode != ErrorMode::Ignore {
            self.push(Severity::Warning, loc, message.into());
        }
    }

    /// A warning that is reported only the first time `key` is seen.
    pub fn warning_once(&mut self, key: &str, loc: &Loc, message: impl Into<String>) {
        if self.warned_once.insert(key.to_string()) {
            self.warning(loc, message);
        }
    }

    fn push(&mut self, severity: Severity, loc: &Loc, message: String) {
        if self.items.len() < self.max_items.max(1) {
            self.items.push(Diagnostic {
                severity,
                loc: loc.clone(),
                message,
            });
        }
    }

    /// What has been reported so far, for `rewind`.
    pub(crate) fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            items: self.items.len(),
            errors: self.errors,
            warnings: self.warnings,
            aborted: self.aborted,
        }
    }

    /// Takes back everything reported since `at` (by `error` and `warning`; not
    /// `warning_once`'s memory of keys, nor `mode`, which only requests carried out change).
    /// A stream read in pieces parses again a request that the end of a piece cut short,
    /// and its first try's errors are not the input's.
    pub(crate) fn rewind(&mut self, at: Checkpoint) {
        self.items.truncate(at.items);
        self.errors = at.errors;
        self.warnings = at.warnings;
        self.aborted = at.aborted;
    }

    pub fn has_errors(&self) -> bool {
        self.errors > 0
    }

    /// Removes and returns the diagnostics collected so far (counts are kept).
    pub fn drain(&mut self) -> Vec<Diagnostic> {
        std::mem::take(&mut self.items)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn newlines_are_counted_across_block_edges() {
        // Every byte a newline, and newlines at and around multiples of the block size.
        for len in [0, 1, 254, 255, 256, 510, 511, 1000] {
            let all = vec![b'\n'; len];
            assert_eq!(count_newlines(&all), len);
            let some: Vec<u8> = (0..len)
                .map(|i| if i % 7 == 3 { b'\n' } else { b'x' })
                .collect();
            let want = some.iter().filter(|&&b| b == b'\n').count();
            assert_eq!(count_newlines(&some), want);
        }
        assert_eq!(end_loc(b"A\nB\n\n  \n", "f").line, 2);
    }
}
