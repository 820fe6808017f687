//! Diagnostics: errors and warnings with source spans, rendered once at the
//! edge with codespan-reporting (`scene.xml:12:7`, the source line, a caret,
//! a help line).
//!
//! Every stage pushes into one [`Diagnostics`] sink, so a run reports all
//! the errors it can find, then a count.

use codespan_reporting::diagnostic::{Diagnostic as CsDiagnostic, Label, Severity as CsSeverity};
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term;
use std::ops::Range;

/// A byte range in one source file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Span {
    pub file: FileId,
    pub start: u32,
    pub end: u32,
}

impl Span {
    pub fn new(file: FileId, range: Range<usize>) -> Span {
        Span {
            file,
            start: range.start as u32,
            end: range.end as u32,
        }
    }
    pub fn range(self) -> Range<usize> {
        self.start as usize..self.end as usize
    }
}

/// Index of a source file in [`Sources`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub struct FileId(pub u32);

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    Error,
    Warning,
}

/// One message.
#[derive(Clone, Debug)]
pub struct Diagnostic {
    pub severity: Severity,
    pub message: String,
    /// The primary location and what to say under the caret.
    pub primary: Option<(Span, String)>,
    /// Further locations.
    pub secondary: Vec<(Span, String)>,
    /// `help: ...` lines.
    pub help: Vec<String>,
    /// Other notes (element path, cycle, ...).
    pub notes: Vec<String>,
}

impl Diagnostic {
    pub fn error(message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            message: message.into(),
            primary: None,
            secondary: Vec::new(),
            help: Vec::new(),
            notes: Vec::new(),
        }
    }
    pub fn warning(message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(message)
        }
    }
    pub fn at(mut self, span: Span, label: impl Into<String>) -> Diagnostic {
        self.primary = Some((span, label.into()));
        self
    }
    pub fn also(mut self, span: Span, label: impl Into<String>) -> Diagnostic {
        self.secondary.push((span, label.into()));
        self
    }
    pub fn help(mut self, help: impl Into<String>) -> Diagnostic {
        self.help.push(help.into());
        self
    }
    pub fn note(mut self, note: impl Into<String>) -> Diagnostic {
        self.notes.push(note.into());
        self
    }
}

/// The source files that diagnostics point into.
#[derive(Default)]
pub struct Sources {
    files: SimpleFiles<String, String>,
}

impl Sources {
    pub fn add(&mut self, name: String, text: String) -> FileId {
        FileId(self.files.add(name, text) as u32)
    }
    pub fn text(&self, id: FileId) -> &str {
        self.files
            .get(id.0 as usize)
            .map(|f| f.source().as_str())
            .unwrap_or("")
    }
    pub fn name(&self, id: FileId) -> &str {
        self.files
            .get(id.0 as usize)
            .map(|f| f.name().as_str())
            .unwrap_or("")
    }
    /// 1-based line and column of a byte offset.
    pub fn line_col(&self, span: Span) -> (usize, usize) {
        let text = self.text(span.file);
        let upto = &text[..(span.start as usize).min(text.len())];
        let line = upto.matches('\n').count() + 1;
        let col = upto.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        (line, col)
    }
}

/// The sink every stage reports into.
#[derive(Default)]
pub struct Diagnostics {
    pub list: Vec<Diagnostic>,
}

impl Diagnostics {
    pub fn push(&mut self, d: Diagnostic) {
        self.list.push(d);
    }
    pub fn error_count(&self) -> usize {
        self.list
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .count()
    }
    pub fn warning_count(&self) -> usize {
        self.list
            .iter()
            .filter(|d| d.severity == Severity::Warning)
            .count()
    }
    pub fn has_errors(&self) -> bool {
        self.error_count() > 0
    }

    /// Renders every diagnostic (errors and warnings in the order found),
    /// then a count line. `color` adds terminal colours.
    pub fn render(&self, sources: &Sources, color: bool) -> String {
        let config = term::Config::default();
        let mut out = String::new();
        // In file order; messages without a location last.
        let mut sorted: Vec<&Diagnostic> = self.list.iter().collect();
        sorted.sort_by_key(|d| {
            d.primary
                .as_ref()
                .map_or((u32::MAX, u32::MAX), |(s, _)| (s.file.0, s.start))
        });
        for d in sorted {
            let cs = to_codespan(d);
            if color {
                let mut buf = term::termcolor::Buffer::ansi();
                let styles = term::Styles::default();
                let mut w = term::StylesWriter::new(&mut buf, &styles);
                if term::emit_to_write_style(&mut w, &config, &sources.files, &cs).is_ok() {
                    out.push_str(&String::from_utf8_lossy(buf.as_slice()));
                    continue;
                }
            }
            match term::emit_into_string(&config, &sources.files, &cs) {
                Ok(s) => out.push_str(&s),
                Err(_) => {
                    out.push_str(&format!("{}: {}\n", severity_word(d.severity), d.message));
                }
            }
        }
        let (e, w) = (self.error_count(), self.warning_count());
        if e > 0 || w > 0 {
            out.push_str(&count_line(e, w));
            out.push('\n');
        }
        out
    }
}

fn severity_word(s: Severity) -> &'static str {
    match s {
        Severity::Error => "error",
        Severity::Warning => "warning",
    }
}

fn plural(n: usize, word: &str) -> String {
    if n == 1 {
        format!("1 {word}")
    } else {
        format!("{n} {word}s")
    }
}

/// `2 errors, 1 warning` style summary.
pub fn count_line(errors: usize, warnings: usize) -> String {
    match (errors, warnings) {
        (0, w) => format!("{} emitted", plural(w, "warning")),
        (e, 0) => format!("{} emitted; no output written", plural(e, "error")),
        (e, w) => format!(
            "{}, {} emitted; no output written",
            plural(e, "error"),
            plural(w, "warning")
        ),
    }
}

fn to_codespan(d: &Diagnostic) -> CsDiagnostic<usize> {
    let severity = match d.severity {
        Severity::Error => CsSeverity::Error,
        Severity::Warning => CsSeverity::Warning,
    };
    let mut labels = Vec::new();
    if let Some((span, msg)) = &d.primary {
        labels.push(Label::primary(span.file.0 as usize, span.range()).with_message(msg));
    }
    for (span, msg) in &d.secondary {
        labels.push(Label::secondary(span.file.0 as usize, span.range()).with_message(msg));
    }
    let mut notes: Vec<String> = d.help.iter().map(|h| format!("help: {h}")).collect();
    notes.extend(d.notes.iter().cloned());
    CsDiagnostic::new(severity)
        .with_message(&d.message)
        .with_labels(labels)
        .with_notes(notes)
}

/// The nearest of `candidates` to `word` by edit distance, if it is close
/// enough to be a plausible misspelling.
pub fn nearest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let lower = word.to_ascii_lowercase();
    candidates
        .into_iter()
        .map(|c| (levenshtein(&lower, &c.to_ascii_lowercase()), c))
        .filter(|(d, c)| {
            let len = c.len().max(word.len());
            let limit = if len >= 4 { (len / 3).max(2) } else { 1 };
            *d <= limit
        })
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// Edit distance counting a swap of two neighbours as one edit (optimal
/// string alignment), so `widht` is one edit from `width`.
fn levenshtein(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = v;
        }
    }
    d[a.len()][b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_finds_misspellings() {
        assert_eq!(
            nearest("atenuation", ["attenuation", "power"]),
            Some("attenuation")
        );
        assert_eq!(
            nearest("attenutation", ["attenuation", "power"]),
            Some("attenuation")
        );
        assert_eq!(nearest("Camera", ["camera", "light"]), Some("camera"));
        assert_eq!(nearest("zzzz", ["camera", "light"]), None);
        assert_eq!(nearest("widht", ["width", "height"]), Some("width"));
    }

    #[test]
    fn line_col_counts_from_one() {
        let mut s = Sources::default();
        let f = s.add("a.xml".into(), "ab\ncd\n".into());
        assert_eq!(s.line_col(Span::new(f, 4..5)), (2, 2));
        assert_eq!(s.line_col(Span::new(f, 0..1)), (1, 1));
    }
}
