//! `python:TARGET:Class?key=value&...`: which Python class a predictor name
//! asks for, and the options its constructor gets.

use std::collections::BTreeMap;
use std::path::PathBuf;

/// The prefix that marks a Python predictor on the command line.
pub const PREFIX: &str = "python:";

/// Where the class lives.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Target {
    /// A `.py` file (made absolute, so the server may run anywhere).
    File(PathBuf),
    /// An importable module, `package.module`.
    Module(String),
}

/// A parsed `python:` predictor name.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct PythonSpec {
    /// The name exactly as given (what reports call the predictor).
    pub name: String,
    /// File or module holding the class.
    pub target: Target,
    /// Class name.
    pub class: String,
    /// Constructor keyword arguments (strings, in key order).
    pub options: BTreeMap<String, String>,
}

impl PythonSpec {
    /// Whether `name` asks for a Python predictor.
    pub fn is_python(name: &str) -> bool {
        name.starts_with(PREFIX)
    }

    /// Parses `python:path/to/model.py:Class?k=v` or
    /// `python:package.module:Class?k=v`; errors say what the form is.
    pub fn parse(name: &str) -> Result<Self, String> {
        let rest = name
            .strip_prefix(PREFIX)
            .ok_or_else(|| format!("`{name}` does not start with `{PREFIX}`"))?;
        let (location, query) = match rest.split_once('?') {
            Some((l, q)) => (l, Some(q)),
            None => (rest, None),
        };
        let (target, class) = location.rsplit_once(':').ok_or_else(|| {
            format!(
                "`{name}`: expected python:FILE.py:Class or python:package.module:Class \
                 (the class after the last `:`)"
            )
        })?;
        if !is_identifier(class) {
            return Err(format!(
                "`{name}`: `{class}` is not a Python class name (letters, digits, `_`)"
            ));
        }
        Ok(Self {
            name: name.to_string(),
            target: parse_target(name, target)?,
            class: class.to_string(),
            options: parse_options(name, query)?,
        })
    }

    /// What `python -m trafficloop.serve --predictor` gets: `FILE:Class` or `module:Class`.
    pub fn serve_argument(&self) -> String {
        match &self.target {
            Target::File(p) => format!("{}:{}", p.display(), self.class),
            Target::Module(m) => format!("{m}:{}", self.class),
        }
    }

    /// The options as a JSON object (for `--options`).
    pub fn options_json(&self) -> String {
        serde_json::to_string(&self.options).expect("string map encodes")
    }
}

fn parse_target(name: &str, target: &str) -> Result<Target, String> {
    if target.is_empty() {
        return Err(format!("`{name}`: no file or module before the class name"));
    }
    if target.ends_with(".py") || target.contains('/') || target.contains('\\') {
        let path = PathBuf::from(target);
        if !path.is_file() {
            return Err(format!(
                "`{name}`: file `{target}` does not exist (paths are relative to the current folder)"
            ));
        }
        let abs = std::fs::canonicalize(&path)
            .map_err(|e| format!("`{name}`: cannot resolve `{target}`: {e}"))?;
        return Ok(Target::File(abs));
    }
    if target.split('.').all(is_identifier) {
        return Ok(Target::Module(target.to_string()));
    }
    Err(format!(
        "`{name}`: `{target}` is neither a .py file nor a dotted module name"
    ))
}

fn parse_options(name: &str, query: Option<&str>) -> Result<BTreeMap<String, String>, String> {
    let mut out = BTreeMap::new();
    let Some(query) = query else {
        return Ok(out);
    };
    for pair in query.split('&').filter(|p| !p.is_empty()) {
        let (k, v) = pair
            .split_once('=')
            .ok_or_else(|| format!("`{name}`: option `{pair}` has no value; write key=value"))?;
        if !is_identifier(k) {
            return Err(format!(
                "`{name}`: option `{k}` is not a Python keyword argument name"
            ));
        }
        if out.insert(k.to_string(), v.to_string()).is_some() {
            return Err(format!("`{name}`: option `{k}` is given twice"));
        }
    }
    Ok(out)
}

fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn module_form_with_options() {
        let s =
            PythonSpec::parse("python:my_pkg.models:Net?checkpoint=/a/b.pt&device=cuda").unwrap();
        assert_eq!(s.target, Target::Module("my_pkg.models".into()));
        assert_eq!(s.class, "Net");
        assert_eq!(s.options["checkpoint"], "/a/b.pt");
        assert_eq!(s.options["device"], "cuda");
        assert_eq!(s.serve_argument(), "my_pkg.models:Net");
        assert_eq!(
            s.options_json(),
            r#"{"checkpoint":"/a/b.pt","device":"cuda"}"#
        );
    }

    #[test]
    fn file_form_is_made_absolute() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("m.py");
        std::fs::write(&file, "").unwrap();
        let s = PythonSpec::parse(&format!("python:{}:Cv", file.display())).unwrap();
        assert!(matches!(&s.target, Target::File(p) if p.is_absolute()));
    }

    #[test]
    fn bad_forms_say_what_is_wrong() {
        for (name, needle) in [
            ("python:nocolon", "class after the last"),
            ("python:pkg.mod:9bad", "not a Python class name"),
            ("python:/does/not/exist.py:Cls", "does not exist"),
            ("python:pkg mod:Cls", "neither a .py file"),
            ("python:pkg.mod:Cls?x", "has no value"),
            ("python:pkg.mod:Cls?a=1&a=2", "given twice"),
            ("python:pkg.mod:Cls?a-b=1", "keyword argument"),
            ("python::Cls", "no file or module"),
        ] {
            let e = PythonSpec::parse(name).unwrap_err();
            assert!(e.contains(needle), "{name}: {e}");
        }
    }
}
