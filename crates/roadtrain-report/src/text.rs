//! Reading input files as text, once and clearly: bounded in size, a UTF-8 byte-order mark
//! dropped, a NUL byte or invalid UTF-8 refused with where it is.

// Input-driven code: no indexing that can panic on any input (fuzzed: fuzz/).
#![deny(clippy::indexing_slicing)]

use anyhow::{bail, Context, Result};

/// The largest input file read \[bytes\] (vehicle files, tyre files and tables are far smaller).
pub const MAX_BYTES: u64 = 64 << 20;

/// The file at `path` as text (see [`from_bytes`]).
pub fn read(path: &std::path::Path) -> Result<String> {
    let shown = path.display();
    let meta = std::fs::metadata(path).with_context(|| format!("cannot read `{shown}`"))?;
    if !meta.is_file() {
        bail!("`{shown}` is not a regular file");
    }
    if meta.len() > MAX_BYTES {
        bail!(
            "`{shown}` is {} MB: input files are read up to {} MB",
            meta.len() >> 20,
            MAX_BYTES >> 20
        );
    }
    let bytes = std::fs::read(path).with_context(|| format!("cannot read `{shown}`"))?;
    from_bytes(&bytes, &shown.to_string())
}

/// `bytes` as text: a leading UTF-8 byte-order mark is dropped; a NUL byte (a binary file)
/// or invalid UTF-8 is an error naming `name`, the line and the byte offset.
pub fn from_bytes(bytes: &[u8], name: &str) -> Result<String> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let line_of = |at: usize| bytes.iter().take(at).filter(|&&b| b == b'\n').count() + 1;
    if let Some(at) = bytes.iter().position(|&b| b == 0) {
        bail!(
            "{name}:{}: a NUL byte at byte {at}: this is not a text file",
            line_of(at)
        );
    }
    match std::str::from_utf8(bytes) {
        Ok(s) => Ok(s.to_string()),
        Err(e) => bail!(
            "{name}:{}: invalid UTF-8 at byte {}: the file must be UTF-8 text",
            line_of(e.valid_up_to()),
            e.valid_up_to()
        ),
    }
}

#[cfg(test)]
#[allow(clippy::indexing_slicing)]
mod tests {
    use super::from_bytes;

    #[test]
    fn bom_is_dropped_and_binary_refused_once() {
        assert_eq!(
            from_bytes(b"\xEF\xBB\xBFname = 1", "v.toml").unwrap(),
            "name = 1"
        );
        let e = from_bytes(&[0u8; 1 << 20], "v.toml")
            .unwrap_err()
            .to_string();
        assert_eq!(e, "v.toml:1: a NUL byte at byte 0: this is not a text file");
        let e = from_bytes(b"a\nb\xFF", "t.csv").unwrap_err().to_string();
        assert!(e.starts_with("t.csv:2: invalid UTF-8 at byte 3"), "{e}");
    }
}
