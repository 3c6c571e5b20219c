//! Located compile errors: `file:line:col: error: message`, then the source line and a
//! caret under the column, as a C compiler prints them.

use std::fmt;

/// A place in a source file: an index into `Sources`, line and column from 1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Span {
    pub file: u32,
    pub line: u32,
    pub col: u32,
}

/// The text of every file a compile read (the shader and what it includes), for
/// printing the line an error is on.
#[derive(Clone, Debug, Default)]
pub struct Sources {
    pub files: Vec<(String, String)>,
}

impl Sources {
    pub fn add(&mut self, name: &str, text: String) -> u32 {
        self.files.push((name.to_string(), text));
        (self.files.len() - 1) as u32
    }
    pub fn name(&self, file: u32) -> &str {
        self.files
            .get(file as usize)
            .map_or("<unknown>", |f| f.0.as_str())
    }
    fn line(&self, span: Span) -> Option<&str> {
        let text = &self.files.get(span.file as usize)?.1;
        text.lines().nth(span.line.checked_sub(1)? as usize)
    }
}

/// One error or warning at a place.
#[derive(Clone, Debug, PartialEq)]
pub struct Located {
    pub span: Span,
    pub warning: bool,
    pub message: String,
}

/// The errors (and warnings) of one compile, with the sources they point into.
#[derive(Clone, Debug, Default)]
pub struct CompileErrors {
    pub items: Vec<Located>,
    pub sources: Sources,
}

impl CompileErrors {
    pub fn has_errors(&self) -> bool {
        self.items.iter().any(|d| !d.warning)
    }
    /// The first error's message, for tests.
    pub fn first(&self) -> Option<&Located> {
        self.items.iter().find(|d| !d.warning)
    }
    /// One diagnostic formatted with its source line and caret.
    pub fn format_one(&self, d: &Located) -> String {
        let sev = if d.warning { "warning" } else { "error" };
        let mut s = format!(
            "{}:{}:{}: {sev}: {}",
            self.sources.name(d.span.file),
            d.span.line,
            d.span.col,
            d.message
        );
        if let Some(line) = self.sources.line(d.span) {
            let line = line.replace('\t', " ");
            let caret: String = line
                .chars()
                .take(d.span.col.saturating_sub(1) as usize)
                .map(|_| ' ')
                .collect();
            s.push_str(&format!("\n {line}\n {caret}^"));
        }
        s
    }
}

impl fmt::Display for CompileErrors {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        for (i, d) in self.items.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{}", self.format_one(d))?;
        }
        Ok(())
    }
}

impl std::error::Error for CompileErrors {}

/// Collects diagnostics during one stage; stages stop after too many errors.
#[derive(Debug, Default)]
pub struct Sink {
    pub items: Vec<Located>,
}

/// After this many errors a compile gives up (the rest are usually consequences).
pub const MAX_ERRORS: usize = 20;

impl Sink {
    pub fn error(&mut self, span: Span, message: impl Into<String>) {
        self.push(span, false, message.into());
    }
    pub fn warning(&mut self, span: Span, message: impl Into<String>) {
        self.push(span, true, message.into());
    }
    /// One diagnostic per place and message: a fixpoint pass may meet it twice.
    fn push(&mut self, span: Span, warning: bool, message: String) {
        if !self
            .items
            .iter()
            .any(|d| d.span == span && d.message == message)
        {
            self.items.push(Located {
                span,
                warning,
                message,
            });
        }
    }
    pub fn errors(&self) -> usize {
        self.items.iter().filter(|d| !d.warning).count()
    }
    pub fn full(&self) -> bool {
        self.errors() >= MAX_ERRORS
    }
}
