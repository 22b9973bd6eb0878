//! Numeric grids from `.npy` and CSV files (height maps, start configurations).

use std::path::Path;

use crate::budget::check_one;
use crate::error::{Error, Result};

/// A dense 2-D array of numbers, row-major: `values[r * cols + c]`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Grid {
    pub rows: usize,
    pub cols: usize,
    pub values: Vec<f64>,
    /// For CSV grids, the file line of each row (comments and blank lines
    /// skipped), so that messages point where an editor does.
    pub lines: Option<Vec<usize>>,
}

impl Grid {
    pub fn get(&self, r: usize, c: usize) -> f64 {
        self.values[r * self.cols + c]
    }

    /// Checks that every value is a valid height (finite, >= 0), naming the
    /// offending cell as the file shows it: `[r][c]` for `.npy`, `row R,
    /// column C` (1-based) for CSV.
    pub fn check_heights(&self, csv_style: bool) -> Result<()> {
        for (k, &v) in self.values.iter().enumerate() {
            if !(v.is_finite() && v >= 0.0) {
                let (r, c) = (k / self.cols, k % self.cols);
                let field = match (&self.lines, csv_style) {
                    (Some(lines), true) => format!("row {}, column {}", lines[r], c + 1),
                    (None, true) => format!("row {}, column {}", r + 1, c + 1),
                    _ => format!("[{r}][{c}]"),
                };
                return Err(Error::invalid(field, v, "a height must be a finite number >= 0"));
            }
        }
        Ok(())
    }
}

/// Reads a 2-D `.npy` file of any real dtype, in C or Fortran order.
pub(crate) fn read_npy(path: &Path) -> Result<Grid> {
    let bytes = crate::budget::read_file(path)?;
    npy_from_bytes(&bytes).map_err(|e| e.in_file(path))
}

/// Largest accepted grid, in values: far above any height map, low enough
/// that a corrupt header cannot make the reader allocate without bound.
pub(crate) const MAX_GRID_VALUES: u64 = 1 << 28;

/// Where a `.npy` file's header lies, from its preamble: the magic, two
/// version bytes, then the header length (2 bytes, little-endian, in
/// version 1; 4 in versions 2 and 3). npyz allocates the header length
/// before it reads a byte of the header, so a length that the file cannot
/// hold is refused here, naming it (a 13-byte file claiming a 3.5 GiB header
/// made it allocate 3.5 GiB). `None` when there is no preamble to read (no
/// magic, a file too short for one, an unknown version): npyz refuses those
/// without allocating.
fn npy_header_span(bytes: &[u8]) -> Result<Option<std::ops::Range<usize>>> {
    if !bytes.starts_with(b"\x93NUMPY") {
        return Ok(None);
    }
    let (len, start) = match bytes.get(6) {
        Some(1) => match bytes.get(8..10) {
            Some(b) => (u64::from(u16::from_le_bytes([b[0], b[1]])), 10usize),
            None => return Ok(None),
        },
        Some(2 | 3) => match bytes.get(8..12) {
            Some(b) => (u64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])), 12),
            None => return Ok(None),
        },
        _ => return Ok(None),
    };
    let follow = (bytes.len() - start) as u64;
    if len > follow {
        return Err(Error::parse(
            "header length",
            format!(
                "exceeds the file's {} bytes ({follow} after the {start}-byte preamble): not a valid .npy file",
                bytes.len()
            ),
        )
        .with_value(len));
    }
    Ok(Some(start..start + len as usize))
}

/// What a `.npy` header claims, read before npyz sees it: npyz multiplies
/// the dimensions unchecked and sizes its buffers from them, and a hostile
/// header must neither overflow that nor drive an allocation.
struct NpyClaims {
    shape: Vec<u64>,
    /// Bytes per value (the digits ending `descr`, as in `<f8`), when known.
    value_bytes: Option<u64>,
    fortran: bool,
}

/// The value of `key` in a header's dict text: what follows `'key'` or
/// `"key"` (Python accepts either quote) and the colon.
fn header_value<'h>(header: &'h str, key: &str) -> Option<&'h str> {
    let at = [format!("'{key}'"), format!("\"{key}\"")]
        .iter()
        .filter_map(|k| header.find(k.as_str()).map(|i| i + k.len()))
        .min()?;
    header[at..].trim_start().strip_prefix(':').map(str::trim_start)
}

fn npy_claims(header: &[u8]) -> Option<NpyClaims> {
    let header = std::str::from_utf8(header).ok()?;
    // A tuple as numpy writes it, or a list (npyz accepts both).
    let shape_text = header_value(header, "shape")?;
    let close = match shape_text.chars().next()? {
        '(' => ')',
        '[' => ']',
        _ => return None,
    };
    let tuple = shape_text[1..].split_once(close)?.0;
    let shape =
        tuple.split(',').map(str::trim).filter(|t| !t.is_empty()).map(|t| t.parse().ok()).collect::<Option<_>>()?;
    let descr = header_value(header, "descr").and_then(|r| r.split(['\'', '"']).nth(1));
    let value_bytes = descr.and_then(|d| d.trim_start_matches(|c: char| !c.is_ascii_digit()).parse().ok());
    let fortran = header_value(header, "fortran_order").is_some_and(|r| r.starts_with("True"));
    Some(NpyClaims { shape, value_bytes, fortran })
}

/// Refuses a shape of more values than [`MAX_GRID_VALUES`], over the memory
/// budget, or of more data than the `have` bytes after the header hold.
fn check_npy_shape(shape: &[u64], value_bytes: u64, fortran: bool, have: u64) -> Result<()> {
    let count = shape.iter().try_fold(1u64, |acc, &d| acc.checked_mul(d));
    let Some(n) = count.filter(|&n| n <= MAX_GRID_VALUES) else {
        return Err(Error::invalid("shape", format!("{shape:?}"), format!("more than {MAX_GRID_VALUES} values")));
    };
    // What reading holds at once: the values as read (unless float64),
    // as f64, reordered (Fortran order), and the height map made of them.
    let per_value = 16 + if value_bytes == 8 { 0 } else { value_bytes } + if fortran { 8 } else { 0 };
    check_one("reading the .npy file", "shape", format!("{shape:?}"), "of heights", n as f64 * per_value as f64)?;
    // The data must be there: a short file is refused before npyz sizes
    // anything from the shape.
    match n.checked_mul(value_bytes) {
        Some(need) if have >= need => Ok(()),
        need => Err(Error::parse(
            "",
            format!(
                "not a valid .npy file: shape {shape:?} needs {} bytes of data, the file has {have}",
                need.map_or_else(|| "more than 2^64".to_string(), |n| n.to_string())
            ),
        )),
    }
}

/// Deepest nesting of brackets in a `.npy` header that is read: numpy
/// writes a dict holding a shape tuple (2 levels), structured dtypes reach
/// 4. npyz's header parser takes exponential time on deep nesting, so a
/// deeper header is refused before it sees it.
const MAX_HEADER_NESTING: usize = 6;

/// The deepest bracket nesting of a header's text, outside quoted strings.
fn header_nesting(header: &[u8]) -> usize {
    let (mut depth, mut deepest, mut quote) = (0usize, 0usize, None);
    for &b in header {
        match (quote, b) {
            (Some(q), _) if b == q => quote = None,
            (Some(_), _) => {}
            (None, b'\'' | b'"') => quote = Some(b),
            (None, b'(' | b'[' | b'{') => {
                depth += 1;
                deepest = deepest.max(depth);
            }
            (None, b')' | b']' | b'}') => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    deepest
}

/// Parses `.npy` bytes; see [`read_npy`].
pub(crate) fn npy_from_bytes(bytes: &[u8]) -> Result<Grid> {
    let bad = |m: String| Error::parse("", format!("not a valid .npy file: {m}"));
    let span = npy_header_span(bytes)?;
    if let Some(span) = &span {
        let header = &bytes[span.clone()];
        let nesting = header_nesting(header);
        if nesting > MAX_HEADER_NESTING {
            return Err(bad(format!("its header nests brackets {nesting} deep (a numpy header has at most 4)")));
        }
        if let Some(claims) = npy_claims(header) {
            let have = (bytes.len() - span.end) as u64;
            check_npy_shape(&claims.shape, claims.value_bytes.unwrap_or(8), claims.fortran, have)?;
        }
    }
    let npy = npyz::NpyFile::new(bytes).map_err(|e| bad(e.to_string()))?;
    let shape = npy.shape().to_vec();
    // npyz's own reading of the shape and dtype, checked the same way before
    // any data is read: the scan above may not follow every header npyz
    // reads, or may find a `'shape'` that npyz does not take for the key.
    let value_bytes = npy.dtype().num_bytes().map_or(u64::MAX, |b| b as u64);
    let have = span.map_or(0, |s| (bytes.len() - s.end) as u64);
    check_npy_shape(&shape, value_bytes, npy.order() == npyz::Order::Fortran, have)?;
    if shape.len() != 2 {
        return Err(Error::invalid("shape", format!("{shape:?}"), "a height map must be a 2-D array"));
    }
    let (rows, cols) = (shape[0] as usize, shape[1] as usize);
    let order = npy.order();
    let dtype = npy.dtype();
    let values: Vec<f64> = match dtype.descr().trim_matches('\'') {
        d if d.ends_with("f8") => npy.into_vec::<f64>().map_err(|e| bad(e.to_string()))?,
        d if d.ends_with("f4") => {
            npy.into_vec::<f32>().map_err(|e| bad(e.to_string()))?.into_iter().map(f64::from).collect()
        }
        d if d.ends_with("i8") => {
            npy.into_vec::<i64>().map_err(|e| bad(e.to_string()))?.into_iter().map(|v| v as f64).collect()
        }
        d if d.ends_with("i4") => {
            npy.into_vec::<i32>().map_err(|e| bad(e.to_string()))?.into_iter().map(f64::from).collect()
        }
        d if d.ends_with("i2") => {
            npy.into_vec::<i16>().map_err(|e| bad(e.to_string()))?.into_iter().map(f64::from).collect()
        }
        d if d.ends_with("u1") => {
            npy.into_vec::<u8>().map_err(|e| bad(e.to_string()))?.into_iter().map(f64::from).collect()
        }
        d if d.ends_with("u2") => {
            npy.into_vec::<u16>().map_err(|e| bad(e.to_string()))?.into_iter().map(f64::from).collect()
        }
        d if d.ends_with("u4") => {
            npy.into_vec::<u32>().map_err(|e| bad(e.to_string()))?.into_iter().map(f64::from).collect()
        }
        d => {
            return Err(Error::unsupported(
                "dtype",
                format!("unsupported .npy dtype {d}; use float64, float32 or an integer type"),
            ));
        }
    };
    if values.len() != rows * cols {
        return Err(bad(format!("shape {shape:?} needs {} values, the file has {}", rows * cols, values.len())));
    }
    let values = match order {
        npyz::Order::C => values,
        // Fortran order stores element [r][c] at r + c * rows.
        npyz::Order::Fortran => (0..rows * cols).map(|k| values[(k / cols) + (k % cols) * rows]).collect(),
    };
    if rows == 0 || cols == 0 {
        return Err(Error::invalid("shape", format!("{shape:?}"), "the array is empty"));
    }
    Ok(Grid { rows, cols, values, lines: None })
}

/// Reads CSV rows of numbers, whitespace around cells allowed, `#` comments
/// skipped. A first row that is entirely non-numeric is a header and skipped
/// when `header_allowed`. All rows must have the same length.
pub(crate) fn read_csv(path: &Path, header_allowed: bool) -> Result<Grid> {
    let text = crate::budget::read_text(path)?;
    csv_from_str(&text, header_allowed).map_err(|e| e.in_file(path))
}

/// Parses CSV text; see [`read_csv`]. Fields are named `row R, column C`
/// (1-based, as a spreadsheet shows them).
pub(crate) fn csv_from_str(text: &str, header_allowed: bool) -> Result<Grid> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .trim(csv::Trim::All)
        .flexible(true)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let mut values = Vec::new();
    let mut cols = 0usize;
    let mut rows = 0usize;
    let mut lines = Vec::new();
    for (k, record) in reader.records().enumerate() {
        let record = record.map_err(|e| Error::parse("", format!("malformed CSV: {e}")))?;
        let line = record.position().map_or(k + 1, |p| p.line() as usize);
        if record.iter().all(str::is_empty) {
            continue;
        }
        if rows == 0 && header_allowed && record.iter().all(|c| c.parse::<f64>().is_err()) {
            continue;
        }
        if rows == 0 {
            cols = record.len();
        } else if record.len() != cols {
            return Err(Error::invalid(
                format!("row {line}"),
                format!("{} cells", record.len()),
                format!("expected {cols} like the first row"),
            ));
        }
        for (c, cell) in record.iter().enumerate() {
            let v: f64 = cell.parse().map_err(|_| {
                Error::parse(format!("row {line}, column {}", c + 1), format!("`{cell}` is not a number"))
            })?;
            values.push(v);
            // The values and the height map made of them, checked as they
            // grow: a file of short numbers holds more values than its size
            // suggests.
            if values.len().is_multiple_of(1 << 16) {
                let so_far = format!("{} values so far", values.len());
                check_one("reading the CSV file", "", so_far, "of heights", values.len() as f64 * 16.0)
                    .map_err(|e| e.with_field(format!("row {line}")))?;
            }
        }
        lines.push(line);
        rows += 1;
    }
    if rows == 0 {
        return Err(Error::invalid("", "no rows", "the CSV file holds no numbers"));
    }
    Ok(Grid { rows, cols, values, lines: Some(lines) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_accepts_spaces_headers_and_comments() {
        let g = csv_from_str("x,y,z,theta\n8,8 ,5,-1.5\n# note\n 1 , 2,3,4\n", true).unwrap();
        assert_eq!((g.rows, g.cols), (2, 4));
        assert_eq!(g.get(0, 1), 8.0);
        assert_eq!(g.get(1, 0), 1.0);
        let e = csv_from_str("1,2\n3,abc\n", false).unwrap_err();
        assert_eq!(e.field(), "row 2, column 2");
        assert!(e.message().contains("abc"));
        assert!(csv_from_str("1,2\n3\n", false).unwrap_err().field().starts_with("row 2"));
        assert!(csv_from_str("x,y\n", true).is_err());
        assert!(csv_from_str("x,y\n1,2\n", false).is_err());
    }

    fn npy_bytes(descr: &str, fortran: bool, shape: &str, data: &[u8]) -> Vec<u8> {
        let mut header = format!(
            "{{'descr': '{descr}', 'fortran_order': {}, 'shape': {shape}, }}",
            if fortran { "True" } else { "False" }
        );
        while (10 + header.len() + 1) % 64 != 0 {
            header.push(' ');
        }
        header.push('\n');
        let mut out = b"\x93NUMPY\x01\x00".to_vec();
        out.extend_from_slice(&(header.len() as u16).to_le_bytes());
        out.extend_from_slice(header.as_bytes());
        out.extend_from_slice(data);
        out
    }

    #[test]
    fn npy_c_and_fortran_order_agree() {
        let vals: Vec<u8> = [1.0f64, 2.0, 3.0, 4.0, 5.0, 6.0].iter().flat_map(|v| v.to_le_bytes()).collect();
        let c = npy_from_bytes(&npy_bytes("<f8", false, "(2, 3)", &vals)).unwrap();
        assert_eq!((c.rows, c.cols), (2, 3));
        assert_eq!(c.get(0, 2), 3.0);
        assert_eq!(c.get(1, 0), 4.0);
        // The same logical array written in Fortran order: columns first.
        let f_vals: Vec<u8> = [1.0f64, 4.0, 2.0, 5.0, 3.0, 6.0].iter().flat_map(|v| v.to_le_bytes()).collect();
        let f = npy_from_bytes(&npy_bytes("<f8", true, "(2, 3)", &f_vals)).unwrap();
        assert_eq!(c, f);
        let i: Vec<u8> = [1i32, 2, 3, 4].iter().flat_map(|v| v.to_le_bytes()).collect();
        assert_eq!(npy_from_bytes(&npy_bytes("<i4", false, "(2, 2)", &i)).unwrap().get(1, 1), 4.0);
        assert!(npy_from_bytes(&npy_bytes("<f8", false, "(6,)", &vals)).unwrap_err().message().contains("2-D"));
        assert!(npy_from_bytes(&npy_bytes("<f8", false, "(4, 4)", &vals)).is_err());
        assert!(npy_from_bytes(b"not numpy").is_err());
        assert_eq!(
            npy_from_bytes(&npy_bytes("|S4", false, "(2, 2)", &[0; 16])).unwrap_err().kind(),
            crate::ErrorKind::Unsupported
        );
    }
}
