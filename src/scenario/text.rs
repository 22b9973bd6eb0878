//! Text formats (YAML, JSON, TOML) behind one call, with the field path of
//! every deserialisation error recorded.

use std::path::Path;

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::error::{Error, Result};

/// A text format for scenario files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// YAML 1.2.
    Yaml,
    /// JSON.
    Json,
    /// TOML 1.0.
    Toml,
}

impl Format {
    /// The format named by a path's extension (`.yaml`/`.yml`, `.json`, `.toml`).
    pub fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "yaml" | "yml" => Some(Format::Yaml),
            "json" => Some(Format::Json),
            "toml" => Some(Format::Toml),
            _ => None,
        }
    }

    /// The format named by `yaml`, `yml`, `json` or `toml` (any case).
    pub fn from_name(name: &str) -> Option<Format> {
        Self::from_path(Path::new(&format!("x.{name}")))
    }

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Format::Yaml => "yaml",
            Format::Json => "json",
            Format::Toml => "toml",
        }
    }
}

fn path_text(p: &serde_path_to_error::Path) -> String {
    // `?` marks a segment the tracker could not name (e.g. a duplicate key).
    let s = p.to_string();
    let s = s.strip_suffix('?').unwrap_or(&s);
    let s = s.strip_suffix('.').unwrap_or(s);
    if s == "." { String::new() } else { s.to_string() }
}

/// Keeps the first line of a parser message: some parsers append a source
/// snippet, which the field path and the line number already locate.
fn first_line(s: &str) -> String {
    let line = s.lines().map(str::trim).find(|l| !l.is_empty()).unwrap_or("");
    line.strip_prefix("error: ").unwrap_or(line).to_string()
}

/// Deserialises `text` as `T`; errors are [`crate::ErrorKind::Parse`] with the
/// field path of the failure.
pub(crate) fn from_text<T: DeserializeOwned>(text: &str, format: Format) -> Result<T> {
    if text.trim_start_matches('\u{feff}').trim().is_empty() {
        return Err(Error::parse("", "the file is empty"));
    }
    match format {
        Format::Json => {
            let mut de = serde_json::Deserializer::from_str(text);
            let v = serde_path_to_error::deserialize(&mut de)
                .map_err(|e| Error::parse(path_text(e.path()), first_line(&e.inner().to_string())))?;
            de.end().map_err(|e| Error::parse("", e.to_string()))?;
            Ok(v)
        }
        Format::Toml => {
            let de = toml::Deserializer::parse(text).map_err(|e| Error::parse("", toml_message(&e)))?;
            serde_path_to_error::deserialize(de).map_err(|e| Error::parse(path_text(e.path()), toml_message(e.inner())))
        }
        Format::Yaml => {
            let mut field = String::new();
            // NaN and infinities pass through to the validators, which name the
            // field and reject them as Invalid, as in the other formats.
            let mut options = serde_saphyr::Options::default();
            options.non_finite_float_policy = serde_saphyr::NonFiniteFloatPolicy::PassThrough;
            serde_saphyr::with_deserializer_from_str_with_options(text, options, |de| {
                serde_path_to_error::deserialize(de).map_err(|e| {
                    field = path_text(e.path());
                    e.into_inner()
                })
            })
            .map_err(|e| Error::parse(field, yaml_message(&e.to_string())))
        }
    }
}

/// serde-saphyr's messages, with advice meant for programmers reworded for users.
fn yaml_message(s: &str) -> String {
    let msg = first_line(s);
    match msg.split_once(", set DuplicateKeyPolicy") {
        Some((head, _)) => format!("{head} (a key may appear only once in a mapping)"),
        None => msg,
    }
}

/// toml's reason, with the line and column from its first line
/// ("TOML parse error at line 6, column 11") instead of a byte offset.
fn toml_message(e: &toml::de::Error) -> String {
    let reason = e.message().lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join("; ");
    let full = e.to_string();
    let head = first_line(&full);
    match head.split_once(" at ") {
        Some((_, place)) if head.starts_with("TOML parse error") => format!("{reason} (at {place})"),
        _ => reason,
    }
}

/// Serialises `value` in `format`.
pub(crate) fn to_text<T: Serialize>(value: &T, format: Format) -> Result<String> {
    let ser_err = |e: String| Error::unsupported("", format!("cannot write {}: {e}", format.name()));
    match format {
        Format::Json => serde_json::to_string_pretty(value).map(|s| s + "\n").map_err(|e| ser_err(e.to_string())),
        Format::Toml => toml::to_string(value).map_err(|e| ser_err(e.to_string())),
        Format::Yaml => serde_saphyr::to_string(value).map_err(|e| ser_err(e.to_string())),
    }
}
