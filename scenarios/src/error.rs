//! Errors that point into scenario and suite files: `file:line: field
//! `path`: message`. Lines come from the byte spans of toml's own parser
//! (`toml::de::DeTable`), so serde errors and our semantic checks report the
//! same positions.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use toml::de::{DeTable, DeValue};

/// A scenario or suite file problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{}: field `{field}`: {message}", file.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct ScenarioError {
    /// File concerned.
    pub file: PathBuf,
    /// 1-based line, when the problem has a place in the file.
    pub line: Option<usize>,
    /// Dotted field path, e.g. `demand.flows[0].per_hour` (`(file)` for I/O).
    pub field: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

/// A file's text with an index from field paths to byte spans.
#[derive(Debug)]
pub struct Source {
    /// Path as given.
    pub path: PathBuf,
    /// Contents.
    pub text: String,
    /// (path, span of key or item, span of value), in document order.
    fields: Vec<(String, Range<usize>, Range<usize>)>,
}

impl Source {
    /// Reads and indexes a file; syntax errors are reported with their line.
    pub fn read(path: &Path) -> Result<Arc<Self>, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            file: path.to_path_buf(),
            line: None,
            field: "(file)".into(),
            message: format!("cannot read the file: {e}"),
        })?;
        Self::from_text(path, text)
    }

    /// Indexes `text` as the contents of `path`.
    pub fn from_text(path: &Path, text: String) -> Result<Arc<Self>, ScenarioError> {
        let mut fields = Vec::new();
        match DeTable::parse(&text) {
            Ok(doc) => index_table("", doc.get_ref(), &mut fields),
            Err(e) => {
                let line = e.span().map(|s| line_of(&text, s.start));
                return Err(ScenarioError {
                    file: path.to_path_buf(),
                    line,
                    field: "(syntax)".into(),
                    message: format!("not valid TOML: {}", e.message()),
                });
            }
        }
        Ok(Arc::new(Self {
            path: path.to_path_buf(),
            text,
            fields,
        }))
    }

    /// The parsed document (re-parsed: `DeTable` borrows the text).
    pub fn document(&self) -> toml::Spanned<DeTable<'_>> {
        DeTable::parse(&self.text).expect("the text parsed when the source was read")
    }

    /// Line of the field at `path`, or of its deepest existing parent.
    pub fn line_of_path(&self, path: &str) -> Option<usize> {
        let mut p = path.to_string();
        loop {
            if let Some((_, key, _)) = self.fields.iter().find(|(q, _, _)| *q == p) {
                return Some(line_of(&self.text, key.start));
            }
            let cut = p.rfind(['.', '['])?;
            p.truncate(cut);
        }
    }

    /// The deepest field whose key or value span contains `span`.
    pub fn path_at(&self, span: &Range<usize>) -> Option<&str> {
        self.fields
            .iter()
            .filter(|(_, key, value)| {
                (key.start <= span.start && span.end <= key.end.max(key.start + 1))
                    || (value.start <= span.start && span.end <= value.end)
            })
            .max_by_key(|(p, _, _)| p.matches(['.', '[']).count())
            .map(|(p, _, _)| p.as_str())
    }

    /// The deepest field whose value holds `span`.
    fn value_at(&self, span: &Range<usize>) -> Option<&str> {
        self.fields
            .iter()
            .filter(|(_, _, value)| value.start <= span.start && span.end <= value.end)
            .max_by_key(|(p, _, _)| p.matches(['.', '[']).count())
            .map(|(p, _, _)| p.as_str())
    }

    /// An error at `path` (line looked up).
    pub fn error(&self, path: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError {
            file: self.path.clone(),
            line: self.line_of_path(path),
            field: path.to_string(),
            message: message.into(),
        }
    }

    /// Turns a toml/serde error into one naming the field it happened at.
    /// `prefix` is the path of the table that was being deserialized.
    pub fn serde_error(&self, prefix: &str, e: &toml::de::Error) -> ScenarioError {
        let msg = e.message().to_string();
        // A missing field's span is its table's: only a table value can
        // hold it (the root table's span would otherwise match its first key).
        let missing = msg.starts_with("missing field");
        let located = e.span().and_then(|s| {
            let at = if missing {
                self.value_at(&s)
            } else {
                self.path_at(&s)
            };
            at.map(|p| (p.to_string(), s))
        });
        let mut field = located
            .as_ref()
            .map(|(p, _)| p.clone())
            .unwrap_or_else(|| prefix.to_string());
        if let Some(name) = quoted_after(&msg, "missing field `") {
            field = join(&field, name);
        } else if let Some(name) = quoted_after(&msg, "unknown field `")
            && !field.ends_with(name)
        {
            field = join(&field, name);
        }
        let line = located
            .map(|(_, s)| line_of(&self.text, s.start))
            .or_else(|| self.line_of_path(&field))
            // A field missing from the document's root table: the root starts at line 1.
            .or(Some(1));
        ScenarioError {
            file: self.path.clone(),
            line,
            field,
            message: explain(&msg),
        }
    }
}

fn join(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

fn quoted_after<'a>(msg: &'a str, marker: &str) -> Option<&'a str> {
    let rest = &msg[msg.find(marker)? + marker.len()..];
    Some(&rest[..rest.find('`')?])
}

/// Rewords serde's messages to say what is allowed.
fn explain(msg: &str) -> String {
    if msg.contains("untagged enum RangeValue") {
        "must be a number or a [lo, hi] pair of numbers".to_string()
    } else if msg.contains("untagged enum RouteFile") {
        "must be { from = \"<entry>\", to = \"<exit>\" } or a list of lane ids like [0, 4, 9]"
            .to_string()
    } else if msg.starts_with("missing field") {
        "is required but missing".to_string()
    } else if let Some(i) = msg.find(", expected one of") {
        format!(
            "is not allowed here; allowed fields:{}",
            &msg[i + ", expected one of".len()..]
        )
    } else if msg.starts_with("unknown field") {
        "is not allowed here".to_string()
    } else {
        msg.to_string()
    }
}

/// 1-based line of byte offset `at`.
pub fn line_of(text: &str, at: usize) -> usize {
    text[..at.min(text.len())]
        .bytes()
        .filter(|b| *b == b'\n')
        .count()
        + 1
}

fn index_table(
    prefix: &str,
    table: &DeTable<'_>,
    out: &mut Vec<(String, Range<usize>, Range<usize>)>,
) {
    for (k, v) in table.iter() {
        let path = join(prefix, k.get_ref());
        out.push((path.clone(), k.span(), v.span()));
        index_value(&path, v.get_ref(), out);
    }
}

fn index_value(path: &str, v: &DeValue<'_>, out: &mut Vec<(String, Range<usize>, Range<usize>)>) {
    match v {
        DeValue::Table(t) => index_table(path, t, out),
        DeValue::Array(a) => {
            for (i, item) in a.iter().enumerate() {
                let p = format!("{path}[{i}]");
                out.push((p.clone(), item.span(), item.span()));
                index_value(&p, item.get_ref(), out);
            }
        }
        _ => {}
    }
}
