//! Reading input files (configs, gains) with a size cap, so `--config /dev/zero` stops at the cap
//! instead of filling memory, and bad UTF-8 is reported as such with its byte offset.

use std::io::{self, Read};
use std::path::Path;

/// The largest input file read [bytes]: 4 MiB. The paper's config is about 3 KiB and a gains
/// file well under 1 KiB, so anything near the cap is not a config.
pub const MAX_INPUT_BYTES: u64 = 4 * 1024 * 1024;

/// Reads the UTF-8 text of `path`, at most [`MAX_INPUT_BYTES`].
///
/// Errors are `io::Error`s whose message says what to fix: `InvalidData` for a file over the
/// cap ("larger than the 4 MiB cap") or not UTF-8 ("not UTF-8 text: invalid byte at offset N").
pub fn read_text_capped(path: &Path) -> io::Result<String> {
    read_capped_from(std::fs::File::open(path)?, MAX_INPUT_BYTES)
}

/// [`read_text_capped`] over any reader with cap `cap_bytes` (tests use a small cap).
pub fn read_capped_from(reader: impl Read, cap_bytes: u64) -> io::Result<String> {
    let mut bytes = Vec::new();
    // One byte past the cap tells "exactly at the cap" from "over it"; reading stops there.
    reader.take(cap_bytes + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > cap_bytes {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!(
                "it is larger than the {} cap on input files; reading stopped there",
                describe_bytes(cap_bytes)
            ),
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!(
                "it is not UTF-8 text: invalid byte at offset {}",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

/// `4 MiB`, `512 bytes`.
fn describe_bytes(n: u64) -> String {
    const MIB: u64 = 1024 * 1024;
    if n >= MIB && n.is_multiple_of(MIB) {
        format!("{} MiB", n / MIB)
    } else {
        format!("{n} bytes")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stops_at_the_cap_and_names_it() {
        // An endless reader: without the cap this would never return.
        let err = read_capped_from(io::repeat(b'a'), 1024).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidData);
        assert!(err.to_string().contains("1024 bytes cap"), "{err}");
        let full = read_capped_from(&[b'a'; 1024][..], 1024).unwrap();
        assert_eq!(full.len(), 1024, "a file exactly at the cap is read");
        assert!(
            read_text_capped(Path::new("/nonexistent/x"))
                .unwrap_err()
                .kind()
                == io::ErrorKind::NotFound
        );
        assert_eq!(describe_bytes(MAX_INPUT_BYTES), "4 MiB");
    }

    #[test]
    fn bad_utf8_names_the_offset() {
        let err = read_capped_from(&b"ab\xffcd"[..], 1024).unwrap_err();
        assert!(err.to_string().contains("not UTF-8"), "{err}");
        assert!(err.to_string().contains("offset 2"), "{err}");
    }
}
