//! Stage 1: XML text to an element tree that keeps byte spans.
//!
//! Only the XML itself is checked here (well-formedness, no DTD, no stray
//! text, nesting depth); what the elements mean is `resolve`'s job. A syntax
//! error stops the parse: the tree after it cannot be trusted.

use crate::diag::{Diagnostic, Diagnostics, FileId, Span};
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

/// Deepest element nesting accepted (SEMANTICS §1).
pub const MAX_DEPTH: usize = 256;

/// One XML element.
#[derive(Clone, Debug)]
pub struct Element {
    pub name: String,
    /// The start tag, `<` to `>`.
    pub span: Span,
    pub name_span: Span,
    pub attrs: Vec<Attr>,
    pub children: Vec<Element>,
}

/// One attribute with the spans of its name and (unquoted) value.
#[derive(Clone, Debug)]
pub struct Attr {
    pub name: String,
    pub name_span: Span,
    pub value: String,
    pub value_span: Span,
}

impl Element {
    pub fn attr(&self, name: &str) -> Option<&Attr> {
        self.attrs.iter().find(|a| a.name == name)
    }
}

/// Parses `text` (the contents of `file`). Returns the root element, or
/// `None` after reporting why there is none.
pub fn parse(text: &str, file: FileId, diags: &mut Diagnostics) -> Option<Element> {
    let mut reader = Reader::from_str(text);
    reader.config_mut().trim_text(false);
    reader.config_mut().check_end_names = true;
    let base = text.as_ptr() as usize;
    let span_of = |bytes: &[u8], fallback: Span| -> Span {
        let start = (bytes.as_ptr() as usize).wrapping_sub(base);
        if start <= text.len() && start + bytes.len() <= text.len() {
            Span::new(file, start..start + bytes.len())
        } else {
            fallback
        }
    };
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    loop {
        let start = reader.buffer_position() as usize;
        let event = match reader.read_event() {
            Ok(e) => e,
            Err(err) => {
                let pos = (reader.error_position() as usize).min(text.len());
                let end = (pos + 1).min(text.len()).max(pos);
                diags.push(
                    Diagnostic::error(format!("malformed XML: {err}"))
                        .at(Span::new(file, pos..end), "here")
                        .help("fix the XML syntax: every element needs a matching end tag or `/>`, attribute values need quotes"),
                );
                return None;
            }
        };
        let end = (reader.buffer_position() as usize).min(text.len());
        let whole = Span::new(file, start..end);
        match event {
            Event::Start(tag) | Event::Empty(tag) if stack.len() >= MAX_DEPTH => {
                let name_span = span_of(tag.name().into_inner().as_bytes(), whole);
                diags.push(
                    Diagnostic::error(format!("elements are nested more than {MAX_DEPTH} deep"))
                        .at(name_span, "too deep")
                        .help("flatten the scene graph or instance it with `ref`"),
                );
                return None;
            }
            Event::Start(tag) => {
                let el = element(&tag, whole, &span_of, diags);
                stack.push(el);
            }
            Event::Empty(tag) => {
                let el = element(&tag, whole, &span_of, diags);
                if !attach(&mut stack, &mut root, el, diags) {
                    return None;
                }
            }
            Event::End(_) => match stack.pop() {
                Some(el) => {
                    if !attach(&mut stack, &mut root, el, diags) {
                        return None;
                    }
                }
                None => {
                    diags.push(
                        Diagnostic::error("end tag without a start tag").at(whole, "unmatched"),
                    );
                    return None;
                }
            },
            Event::Text(t) => {
                let raw: &[u8] = t.as_bytes();
                if !raw.iter().all(u8::is_ascii_whitespace) {
                    stray_text(whole, text, diags);
                }
            }
            Event::CData(_) | Event::GeneralRef(_) => stray_text(whole, text, diags),
            Event::DocType(_) => {
                diags.push(
                    Diagnostic::error("DTDs and entity declarations are not allowed")
                        .at(whole, "DOCTYPE here")
                        .help("remove the <!DOCTYPE ...> declaration; scenes use plain XML"),
                );
                return None;
            }
            Event::Comment(_) | Event::Decl(_) | Event::PI(_) => {}
            Event::Eof => break,
        }
    }
    if let Some(open) = stack.pop() {
        diags.push(
            Diagnostic::error(format!("`<{}>` is never closed", open.name))
                .at(open.span, "opened here")
                .help(format!(
                    "add `</{}>` or write the element as `<{} ... />`",
                    open.name, open.name
                )),
        );
        return None;
    }
    if root.is_none() {
        diags.push(
            Diagnostic::error("the file holds no XML element")
                .at(Span::new(file, 0..0), "empty")
                .help("a scene file is `<scene> ... </scene>`"),
        );
    }
    root
}

fn stray_text(span: Span, text: &str, diags: &mut Diagnostics) {
    let snippet = text.get(span.range()).unwrap_or("").trim();
    let short: String = snippet.chars().take(30).collect();
    diags.push(
        Diagnostic::error(format!("unexpected text `{short}`"))
            .at(trim_span(span, text), "text is not allowed here")
            .help("all values are attributes, e.g. `<albedo value=\"0.8\"/>`; use `<!-- -->` for comments"),
    );
}

fn trim_span(span: Span, text: &str) -> Span {
    let s = text.get(span.range()).unwrap_or("");
    let lead = s.len() - s.trim_start().len();
    let trail = s.len() - s.trim_end().len();
    let (a, b) = (span.start as usize + lead, span.end as usize - trail);
    if a < b {
        Span::new(span.file, a..b)
    } else {
        span
    }
}

fn attach(
    stack: &mut [Element],
    root: &mut Option<Element>,
    el: Element,
    diags: &mut Diagnostics,
) -> bool {
    if let Some(parent) = stack.last_mut() {
        parent.children.push(el);
        true
    } else if let Some(first) = root {
        diags.push(
            Diagnostic::error("a second top-level element")
                .at(el.span, "after the root element")
                .also(first.span, "the root element")
                .help("put everything inside the one `<scene>` element"),
        );
        false
    } else {
        *root = Some(el);
        true
    }
}

fn element(
    tag: &BytesStart,
    whole: Span,
    span_of: &dyn Fn(&[u8], Span) -> Span,
    diags: &mut Diagnostics,
) -> Element {
    let name_bytes: &[u8] = tag.name().into_inner().as_bytes();
    let name = String::from_utf8_lossy(name_bytes).into_owned();
    let name_span = span_of(name_bytes, whole);
    let mut attrs = Vec::new();
    let mut it = tag.attributes();
    // Duplicates are reported below, with the span of the second one.
    it.with_checks(false);
    for a in it {
        match a {
            Ok(a) => {
                let key: &[u8] = a.key.into_inner().as_bytes();
                let name_span = span_of(key, whole);
                let raw_value: &[u8] = a.value.as_bytes();
                let value_span = span_of(raw_value, whole);
                let value = match a.normalized_value(quick_xml::XmlVersion::Implicit1_0) {
                    Ok(v) => v.into_owned(),
                    Err(e) => {
                        diags.push(
                            Diagnostic::error(format!(
                                "bad character reference in attribute value: {e}"
                            ))
                            .at(value_span, "here")
                            .help("only &lt; &gt; &amp; &quot; &apos; and &#N; are allowed"),
                        );
                        String::new()
                    }
                };
                let aname = String::from_utf8_lossy(key).into_owned();
                if attrs.iter().any(|x: &Attr| x.name == aname) {
                    diags.push(
                        Diagnostic::error(format!("attribute `{aname}` is given twice"))
                            .at(name_span, "again here")
                            .help("remove one of them"),
                    );
                    continue;
                }
                attrs.push(Attr {
                    name: aname,
                    name_span,
                    value,
                    value_span,
                });
            }
            Err(e) => {
                diags.push(
                    Diagnostic::error(format!("malformed attribute: {e}"))
                        .at(whole, "in this tag")
                        .help("attributes are written name=\"value\""),
                );
                break;
            }
        }
    }
    Element {
        name,
        span: whole,
        name_span,
        attrs,
        children: Vec::new(),
    }
}
