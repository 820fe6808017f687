//! Attribute values (SEMANTICS §1): floats, vectors, colours, integers,
//! booleans. Each reader reports its own error with the value's span and
//! says what was expected.

use crate::diag::{nearest, Diagnostic, Diagnostics};
use crate::parse::{Attr, Element};
use glam::{DVec2, DVec3};

/// Parses a finite decimal or scientific float.
pub fn float(s: &str) -> Result<f64, String> {
    let t = s.trim();
    if t.is_empty() {
        return Err("expected a number, found nothing".into());
    }
    if t.contains(',') {
        return Err(format!(
            "`{t}` contains a comma; separate numbers with spaces"
        ));
    }
    if t.split_whitespace().count() > 1 {
        return Err(format!(
            "expected one number, found {}",
            t.split_whitespace().count()
        ));
    }
    let looks_numeric = t
        .bytes()
        .all(|b| b.is_ascii_digit() || b"+-.eE".contains(&b));
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() && looks_numeric => Ok(v),
        Ok(_) if looks_numeric => Err(format!("`{t}` is too large to be a finite number")),
        _ => {
            let l = t.to_ascii_lowercase();
            if l.contains("nan") || l.contains("inf") {
                Err(format!("`{t}` is not a finite number"))
            } else {
                Err(format!("`{t}` is not a number"))
            }
        }
    }
}

/// Parses `n` floats, or 1 broadcast to all `n`.
pub fn floats(s: &str, n: usize) -> Result<Vec<f64>, String> {
    if s.contains(',') {
        return Err(format!(
            "`{}` contains a comma; separate numbers with spaces",
            s.trim()
        ));
    }
    let parts: Vec<&str> = s.split_whitespace().collect();
    if parts.len() != 1 && parts.len() != n {
        return Err(format!("expected 1 or {n} numbers, found {}", parts.len()));
    }
    let vals = parts
        .iter()
        .map(|p| float(p))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(if vals.len() == 1 {
        vec![vals[0]; n]
    } else {
        vals
    })
}

pub fn vec3(s: &str) -> Result<DVec3, String> {
    floats(s, 3).map(|v| DVec3::new(v[0], v[1], v[2]))
}

pub fn vec2(s: &str) -> Result<DVec2, String> {
    floats(s, 2).map(|v| DVec2::new(v[0], v[1]))
}

/// A linear RGB colour, every component >= 0.
pub fn color(s: &str) -> Result<DVec3, String> {
    let c = vec3(s)?;
    if c.min_element() < 0.0 {
        return Err(format!(
            "colour `{}` has a negative component; colours are linear RGB >= 0",
            s.trim()
        ));
    }
    Ok(c)
}

pub fn boolean(s: &str) -> Result<bool, String> {
    match s.trim() {
        "true" => Ok(true),
        "false" => Ok(false),
        t => Err(format!("`{t}` is not a boolean; write `true` or `false`")),
    }
}

pub fn integer(s: &str) -> Result<i64, String> {
    let t = s.trim();
    t.parse::<i64>().map_err(|_| {
        if t.parse::<f64>().is_ok() {
            format!("`{t}` is not a whole number")
        } else {
            format!("`{t}` is not an integer")
        }
    })
}

/// Reads the attributes of one element against the list it allows.
pub struct Attrs<'e> {
    pub el: &'e Element,
    pub path: String,
}

/// An attribute spelling accepted with a warning.
pub struct Alias {
    pub alias: &'static str,
    pub name: &'static str,
}

pub const ATTR_ALIASES: &[Alias] = &[
    Alias {
        alias: "attenutation",
        name: "attenuation",
    },
    Alias {
        alias: "obj",
        name: "filename",
    },
];

impl<'e> Attrs<'e> {
    /// Reports every attribute not in `allowed` (with the nearest valid
    /// name); warns for aliases. `extra_help` explains where a known but
    /// misplaced attribute belongs.
    pub fn new(
        el: &'e Element,
        path: String,
        allowed: &[&str],
        diags: &mut Diagnostics,
    ) -> Attrs<'e> {
        for a in &el.attrs {
            if allowed.contains(&a.name.as_str()) {
                continue;
            }
            if let Some(al) = ATTR_ALIASES
                .iter()
                .find(|al| al.alias == a.name && allowed.contains(&al.name))
            {
                diags.push(
                    Diagnostic::warning(format!(
                        "`{}` is an old spelling of `{}`",
                        al.alias, al.name
                    ))
                    .at(a.name_span, "accepted as an alias")
                    .help(format!("write `{}`", al.name))
                    .note(format!("in {path}")),
                );
                if let Some(canon) = el.attr(al.name) {
                    diags.push(
                        Diagnostic::error(format!(
                            "both `{}` and its alias `{}` are given",
                            al.name, al.alias
                        ))
                        .at(a.name_span, "alias here")
                        .also(canon.name_span, "attribute here")
                        .help(format!("keep only `{}`", al.name))
                        .note(format!("in {path}")),
                    );
                }
                continue;
            }
            let mut d =
                Diagnostic::error(format!("unknown attribute `{}` on `<{}>`", a.name, el.name))
                    .at(a.name_span, "unknown attribute");
            if let Some(n) = nearest(&a.name, allowed.iter().copied()) {
                d = d.help(format!("did you mean `{n}`?"));
            } else if allowed.is_empty() {
                d = d.help(format!("`<{}>` takes no attributes here", el.name));
            } else {
                d = d.help(format!(
                    "`<{}>` takes {}",
                    el.name,
                    allowed
                        .iter()
                        .map(|a| format!("`{a}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
            diags.push(d.note(format!("in {path}")));
        }
        Attrs { el, path }
    }

    /// The attribute `name` or its alias.
    pub fn get(&self, name: &str) -> Option<&'e Attr> {
        self.el.attr(name).or_else(|| {
            ATTR_ALIASES
                .iter()
                .find(|al| al.name == name)
                .and_then(|al| self.el.attr(al.alias))
        })
    }

    fn err(&self, diags: &mut Diagnostics, a: &Attr, msg: String, help: &str) {
        let mut d = Diagnostic::error(format!(
            "invalid `{}` on `<{}>`: {msg}",
            a.name, self.el.name
        ))
        .at(a.value_span, "invalid value");
        if !help.is_empty() {
            d = d.help(help.to_string());
        }
        diags.push(d.note(format!("in {}", self.path)));
    }

    /// Reports a missing required attribute.
    pub fn missing(&self, diags: &mut Diagnostics, name: &str, example: &str) {
        diags.push(
            Diagnostic::error(format!("`<{}>` needs the attribute `{name}`", self.el.name))
                .at(self.el.name_span, format!("`{name}` missing"))
                .help(format!("add {name}=\"{example}\""))
                .note(format!("in {}", self.path)),
        );
    }

    fn read<T>(
        &self,
        diags: &mut Diagnostics,
        name: &str,
        parse: impl Fn(&str) -> Result<T, String>,
        help: &str,
    ) -> Option<Result<T, ()>> {
        let a = self.get(name)?;
        Some(parse(&a.value).map_err(|m| self.err(diags, a, m, help)))
    }

    /// A value with a default; on error the default is returned (the
    /// error is reported, so no output is written).
    pub fn or<T>(
        &self,
        diags: &mut Diagnostics,
        name: &str,
        default: T,
        parse: impl Fn(&str) -> Result<T, String>,
        help: &str,
    ) -> T {
        match self.read(diags, name, parse, help) {
            Some(Ok(v)) => v,
            _ => default,
        }
    }

    /// A required value; `None` after reporting it missing or invalid.
    pub fn required<T>(
        &self,
        diags: &mut Diagnostics,
        name: &str,
        example: &str,
        parse: impl Fn(&str) -> Result<T, String>,
        help: &str,
    ) -> Option<T> {
        match self.read(diags, name, parse, help) {
            Some(Ok(v)) => Some(v),
            Some(Err(())) => None,
            None => {
                self.missing(diags, name, example);
                None
            }
        }
    }

    /// A string that must be one of `choices`.
    pub fn choice(
        &self,
        diags: &mut Diagnostics,
        name: &str,
        choices: &[&'static str],
        default: Option<&'static str>,
    ) -> Option<&'static str> {
        let Some(a) = self.get(name) else {
            if default.is_none() {
                self.missing(diags, name, choices[0]);
            }
            return default;
        };
        if let Some(c) = choices.iter().find(|c| **c == a.value.trim()) {
            return Some(c);
        }
        let list = choices
            .iter()
            .map(|c| format!("`{c}`"))
            .collect::<Vec<_>>()
            .join(", ");
        let mut d = Diagnostic::error(format!(
            "unknown {name} `{}` for `<{}>`",
            a.value, self.el.name
        ))
        .at(a.value_span, format!("not one of {list}"));
        d = match nearest(&a.value, choices.iter().copied()) {
            Some(n) => d.help(format!("did you mean `{n}`?")),
            None => d.help(format!("{name} is one of {list}")),
        };
        diags.push(d.note(format!("in {}", self.path)));
        None
    }
}

/// Range checks shared by several attributes.
pub fn in_range_int(lo: i64, hi: i64) -> impl Fn(&str) -> Result<i64, String> {
    move |s| {
        let v = integer(s)?;
        if v < lo || v > hi {
            Err(format!("{v} is out of range {lo}..={hi}"))
        } else {
            Ok(v)
        }
    }
}

pub fn float_where(
    pred: impl Fn(f64) -> bool,
    what: &'static str,
) -> impl Fn(&str) -> Result<f64, String> {
    move |s| {
        let v = float(s)?;
        if pred(v) {
            Ok(v)
        } else {
            Err(format!("{v} is out of range: {what}"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_broadcast_and_reject() {
        assert_eq!(vec3("1").unwrap(), DVec3::ONE);
        assert_eq!(vec3(" 1 2.5e1 -3 ").unwrap(), DVec3::new(1.0, 25.0, -3.0));
        assert!(vec3("1 2").is_err());
        assert!(vec3("1,2,3").is_err());
        assert!(vec3("1 nan 2").is_err());
        assert!(float("inf").is_err());
        assert!(float("1e400").is_err());
        assert!(float("infinity").is_err());
        assert!(float("0x10").is_err());
        assert!(color("-1 0 0").is_err());
        assert_eq!(vec2("0.5").unwrap(), DVec2::splat(0.5));
    }

    #[test]
    fn ints_and_bools() {
        assert_eq!(integer("42").unwrap(), 42);
        assert!(integer("4.5").is_err());
        assert!(boolean("True").is_err());
        assert!(boolean("true").unwrap());
        assert!(in_range_int(1, 16384)("0").is_err());
    }
}
