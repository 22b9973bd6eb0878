//! The memory budget: work whose memory would exceed it is refused before
//! anything is allocated.
//!
//! vp4d lives inside long-running host programs (DCC tools, engines). A
//! request that needs more memory than the machine has would otherwise end
//! in the allocator's abort, which takes the host down with it. So every
//! entry point that sizes its memory from its input (a loaded map or mesh, a
//! planning run's lattice and tables, a coverage engine's render targets, a
//! batch of views, a clustering run) first estimates what it will need and
//! compares it with this budget; over it, the call fails with an error of
//! kind [`ErrorKind::TooLarge`](crate::error::ErrorKind::TooLarge) (`VP4D_STATUS_TOO_LARGE` in C) that names
//! the field that drives the estimate, its value, the estimate and the
//! budget.
//!
//! The budget is one process-wide setting, since it protects the process:
//! [`set_memory_budget`] (C `vp4d_set_memory_budget`, CLI `--memory-budget`),
//! else the environment variable `VP4D_MEMORY_BUDGET` (bytes, or a number
//! with a `K`, `M`, `G` or `T` suffix, binary multiples: `8G` is 8 GiB), else
//! [`DEFAULT_MEMORY_BUDGET`] (4 GiB). Estimates count the large buffers
//! only (those that grow with the input), so they are a lower bound of the
//! real use, close to it where it matters: far past the budget.

use std::fmt;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Error, Result};

/// The budget when neither [`set_memory_budget`] nor `VP4D_MEMORY_BUDGET`
/// says otherwise: 4 GiB.
pub const DEFAULT_MEMORY_BUDGET: u64 = 4 << 30;

/// The smallest budget accepted: 1 MiB (less would refuse every world).
pub const MIN_MEMORY_BUDGET: u64 = 1 << 20;

/// 0 means "not set": the environment or the default decides.
static BUDGET: AtomicU64 = AtomicU64::new(0);

/// The budget in force, in bytes.
pub fn memory_budget() -> u64 {
    match BUDGET.load(Ordering::Relaxed) {
        0 => env_budget().unwrap_or(DEFAULT_MEMORY_BUDGET),
        b => b,
    }
}

/// The budget from `VP4D_MEMORY_BUDGET`, when it is set and valid (an
/// invalid value is ignored here; [`parse_bytes`] tells why).
fn env_budget() -> Option<u64> {
    let text = std::env::var("VP4D_MEMORY_BUDGET").ok()?;
    parse_bytes(&text).ok().filter(|&b| b >= MIN_MEMORY_BUDGET)
}

/// Sets the process-wide budget in bytes; 0 goes back to the environment
/// variable or the default. Thread-safe; calls already running keep the
/// budget they checked against.
pub fn set_memory_budget(bytes: u64) -> Result<()> {
    if bytes != 0 && bytes < MIN_MEMORY_BUDGET {
        return Err(Error::invalid(
            "memory_budget",
            bytes,
            format!("must be 0 (the default) or at least {MIN_MEMORY_BUDGET} bytes (1 MiB)"),
        ));
    }
    BUDGET.store(bytes, Ordering::Relaxed);
    Ok(())
}

/// Reads a byte count: digits with an optional `K`, `M`, `G` or `T` suffix
/// (binary: `4G` = 4 GiB; `KiB`, `MB` and the like are read the same way).
pub fn parse_bytes(text: &str) -> Result<u64> {
    let t = text.trim();
    let digits_end = t.find(|c: char| !c.is_ascii_digit() && c != '.').unwrap_or(t.len());
    let (num, unit) = t.split_at(digits_end);
    let scale: u64 = match unit.trim().to_ascii_uppercase().trim_end_matches('B').trim_end_matches('I') {
        "" => 1,
        "K" => 1 << 10,
        "M" => 1 << 20,
        "G" => 1 << 30,
        "T" => 1 << 40,
        _ => return Err(Error::invalid("memory_budget", text, "expected bytes with an optional K, M, G or T suffix")),
    };
    let value: f64 = num
        .parse()
        .map_err(|_| Error::invalid("memory_budget", text, "expected bytes with an optional K, M, G or T suffix"))?;
    let bytes = value * scale as f64;
    if !bytes.is_finite() || bytes < 0.0 || bytes > u64::MAX as f64 {
        return Err(Error::invalid("memory_budget", text, "out of range"));
    }
    Ok(bytes as u64)
}

/// Reads a whole input file (a scenario, a grid, a scene or its external
/// buffer, a COLMAP file), refusing first what cannot be one (see
/// [`check_file`]).
pub fn read_file(path: &Path) -> Result<Vec<u8>> {
    check_file(path)?;
    std::fs::read(path).map_err(|e| Error::io(path, e))
}

/// [`read_file`] of a text file: UTF-8, or a parse error naming the first
/// byte that is not.
pub fn read_text(path: &Path) -> Result<String> {
    String::from_utf8(read_file(path)?)
        .map_err(|e| Error::parse("", format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to())).in_file(path))
}

/// [`read_file`]'s checks, for a file that another reader (the gltf
/// crate's buffer import) will read: a path that is not a regular file (a
/// folder; a FIFO or a device such as `/dev/zero`, whose reading would block
/// or never end) and a file whose size alone is over the memory budget (it
/// is read into memory whole) are refused.
pub fn check_file(path: &Path) -> Result<()> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if meta.is_dir() {
        return Err(Error::io(
            path,
            std::io::Error::new(std::io::ErrorKind::IsADirectory, "is a directory, not a file"),
        ));
    }
    if !meta.is_file() {
        return Err(Error::io(
            path,
            std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a regular file (a device, FIFO or socket)"),
        ));
    }
    check_one("reading the file", "file size", format!("{} bytes", meta.len()), "of file contents", meta.len() as f64)
        .map_err(|e| e.in_file(path))
}

/// A byte count for messages: `230.4 GB`, `1.5 MiB` style, binary units.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Bytes(pub f64);

impl fmt::Display for Bytes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const UNITS: [&str; 7] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
        let mut v = self.0;
        if !v.is_finite() {
            return f.write_str("more than any machine has");
        }
        let mut u = 0;
        while v >= 1024.0 && u + 1 < UNITS.len() {
            v /= 1024.0;
            u += 1;
        }
        if u == 0 { write!(f, "{v:.0} B") } else { write!(f, "{v:.1} {}", UNITS[u]) }
    }
}

/// The memory a piece of work will need, item by item: each item is the
/// field that drives it (`horizon`, `height_map`, `render_scale`), that
/// field's value, what the memory holds, and its size in bytes. Sizes are
/// `f64`, so that products of large counts never overflow.
#[derive(Debug, Clone, Default)]
pub struct Estimate {
    items: Vec<Item>,
}

#[derive(Debug, Clone)]
struct Item {
    field: String,
    value: String,
    what: String,
    bytes: f64,
}

impl Estimate {
    /// An empty estimate.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `bytes` of `what`, driven by `field = value`.
    pub fn add(&mut self, field: impl Into<String>, value: impl fmt::Display, what: impl Into<String>, bytes: f64) {
        self.items.push(Item { field: field.into(), value: value.to_string(), what: what.into(), bytes });
    }

    /// Adds every item of `other`.
    pub fn extend(&mut self, other: &Estimate) {
        self.items.extend(other.items.iter().cloned());
    }

    /// Adds every item of `other` `factor` times over (work done that many
    /// times at once).
    pub fn extend_scaled(&mut self, other: &Estimate, factor: f64) {
        for i in &other.items {
            let what = if factor == 1.0 { i.what.clone() } else { format!("{} x {factor}", i.what) };
            self.items.push(Item { what, bytes: i.bytes * factor, ..i.clone() });
        }
    }

    /// The estimate's total in bytes.
    pub fn total(&self) -> f64 {
        self.items.iter().map(|i| i.bytes).sum()
    }

    /// Fails with [`ErrorKind::TooLarge`](crate::error::ErrorKind::TooLarge) when the total is over the budget
    /// in force. `task` says what would have been allocated ("planning",
    /// "the coverage engine"); the error's field is the largest item's.
    pub fn check(&self, task: &str) -> Result<()> {
        self.check_against(task, memory_budget())
    }

    /// [`Estimate::check`] against an explicit budget.
    pub fn check_against(&self, task: &str, budget: u64) -> Result<()> {
        let total = self.total();
        // NaN counts as over: an estimate that overflowed to NaN is no
        // licence to allocate.
        if total <= budget as f64 {
            return Ok(());
        }
        let mut items: Vec<&Item> = self.items.iter().collect();
        items.sort_by(|a, b| b.bytes.total_cmp(&a.bytes));
        let top = items[0];
        let detail: Vec<String> =
            items.iter().filter(|i| i.bytes > 0.0).take(4).map(|i| format!("{} {}", Bytes(i.bytes), i.what)).collect();
        Err(Error::too_large(
            &top.field,
            &top.value,
            format!(
                "{task} would need an estimated {} ({}), over the memory budget of {} \
                 (set it with vp4d_set_memory_budget, --memory-budget or VP4D_MEMORY_BUDGET)",
                Bytes(total),
                detail.join(", "),
                Bytes(budget as f64),
            ),
        ))
    }
}

/// Checks one item of `bytes` (driven by `field = value`, holding `what`)
/// against the budget, as [`Estimate::check`] does for an estimate of it
/// alone.
pub fn check_one(task: &str, field: &str, value: impl fmt::Display, what: &str, bytes: f64) -> Result<()> {
    let mut e = Estimate::new();
    e.add(field, value, what, bytes);
    e.check(task)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_sizes_and_formats_them() {
        assert_eq!(parse_bytes("4096").unwrap(), 4096);
        assert_eq!(parse_bytes("4G").unwrap(), 4 << 30);
        assert_eq!(parse_bytes("1.5 MiB").unwrap(), 3 << 19);
        assert_eq!(parse_bytes("2tb").unwrap(), 2 << 40);
        assert!(parse_bytes("lots").is_err());
        assert!(parse_bytes("-1").is_err());
        assert_eq!(Bytes(230.4 * (1u64 << 30) as f64).to_string(), "230.4 GiB");
        assert_eq!(Bytes(12.0).to_string(), "12 B");
    }

    #[test]
    fn over_budget_names_the_largest_item() {
        let mut e = Estimate::new();
        e.add("horizon", 100_000, "of value tables", 2e12);
        e.add("drones", 32, "of trajectories", 1e6);
        let err = e.check_against("planning", 4 << 30).unwrap_err();
        assert_eq!(err.kind(), crate::error::ErrorKind::TooLarge);
        assert_eq!(err.field(), "horizon");
        assert_eq!(err.value(), Some("100000"));
        let text = err.to_string();
        assert!(text.contains("1.8 TiB"), "{text}");
        assert!(text.contains("4.0 GiB"), "{text}");
        assert!(e.check_against("planning", u64::MAX).is_ok());
        let mut nan = Estimate::new();
        nan.add("x", 1, "of NaN", f64::NAN);
        assert!(nan.check_against("t", u64::MAX).is_err());
    }
}
