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
    let s = p.to_string();
    if s == "." { String::new() } else { s }
}

/// Keeps the first line of a parser message: some parsers append a source
/// snippet, which the field path and the line number already locate.
fn first_line(s: &str) -> String {
    s.lines()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .unwrap_or("")
        .to_string()
}

/// Deserialises `text` as `T`; errors are [`crate::ErrorKind::Parse`] with the
/// field path of the failure.
pub(crate) fn from_text<T: DeserializeOwned>(text: &str, format: Format) -> Result<T> {
    match format {
        Format::Json => {
            let mut de = serde_json::Deserializer::from_str(text);
            let v = serde_path_to_error::deserialize(&mut de).map_err(|e| {
                Error::parse(path_text(e.path()), first_line(&e.inner().to_string()))
            })?;
            de.end().map_err(|e| Error::parse("", e.to_string()))?;
            Ok(v)
        }
        Format::Toml => {
            let de = toml::Deserializer::parse(text)
                .map_err(|e| Error::parse("", first_line(&e.to_string())))?;
            serde_path_to_error::deserialize(de)
                .map_err(|e| Error::parse(path_text(e.path()), toml_message(e.inner())))
        }
        Format::Yaml => {
            let mut field = String::new();
            serde_saphyr::with_deserializer_from_str(text, |de| {
                serde_path_to_error::deserialize(de).map_err(|e| {
                    field = path_text(e.path());
                    e.into_inner()
                })
            })
            .map_err(|e| Error::parse(field, first_line(&e.to_string())))
        }
    }
}

fn toml_message(e: &toml::de::Error) -> String {
    let msg = first_line(e.message());
    match e.span() {
        Some(span) => format!("{msg} (at byte {})", span.start),
        None => msg,
    }
}

/// Serialises `value` in `format`.
pub(crate) fn to_text<T: Serialize>(value: &T, format: Format) -> Result<String> {
    let ser_err =
        |e: String| Error::unsupported("", format!("cannot write {}: {e}", format.name()));
    match format {
        Format::Json => serde_json::to_string_pretty(value)
            .map(|s| s + "\n")
            .map_err(|e| ser_err(e.to_string())),
        Format::Toml => toml::to_string(value).map_err(|e| ser_err(e.to_string())),
        Format::Yaml => serde_saphyr::to_string(value).map_err(|e| ser_err(e.to_string())),
    }
}
