//! Opening input files safely: only regular files are read (a device such as `/dev/zero`, a
//! FIFO, a socket or a folder is refused before a byte is read, so it can neither block nor fill
//! memory), and text inputs are refused when they are UTF-16 or binary, before they are parsed.

use std::fs::File;
use std::io::{Error, ErrorKind, Read};
use std::path::Path;

/// How many bytes at the start of a text input are looked at for NUL bytes.
const SNIFF: usize = 8192;

/// What a file is, in words, for a message that refuses it: "a folder", "a symbolic link" (for
/// metadata read without following links), "a character device", "a block device", "a FIFO
/// (named pipe)", "a socket" or "a regular file".
pub fn file_kind(meta: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_dir() {
        "a folder"
    } else if t.is_symlink() {
        "a symbolic link"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_fifo() {
        "a FIFO (named pipe)"
    } else if t.is_socket() {
        "a socket"
    } else {
        "a regular file"
    }
}

/// Opens `path` for reading when it is a regular file (a symbolic link to one is followed).
/// The kind is checked before the file is opened, so a FIFO never blocks.
///
/// # Errors
/// The operating system's error, or [`ErrorKind::InvalidInput`] saying what the path is
/// (`is a character device, not a regular file`).
pub fn open_regular(path: &Path) -> std::io::Result<File> {
    let refuse = |meta: &std::fs::Metadata| {
        Error::new(
            ErrorKind::InvalidInput,
            format!(
                "is {}, not a regular file; give a file to read",
                file_kind(meta)
            ),
        )
    };
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(refuse(&meta));
    }
    let file = File::open(path)?;
    // It may have been replaced between the two looks.
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(refuse(&meta));
    }
    Ok(file)
}

/// Reads a whole regular file ([`open_regular`]).
///
/// # Errors
/// As [`open_regular`], and read errors.
pub fn read_regular(path: &Path) -> std::io::Result<Vec<u8>> {
    let mut file = open_regular(path)?;
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// Why the start of a text file is not UTF-8 text, if it is not: a UTF-16 or UTF-32
/// byte-order mark, or a NUL byte among its first 8 KiB (UTF-16 without a mark, or a binary
/// file).
pub fn not_text(start: &[u8]) -> Option<String> {
    let start = &start[..start.len().min(SNIFF)];
    if start.starts_with(&[0xFF, 0xFE, 0, 0]) || start.starts_with(&[0, 0, 0xFE, 0xFF]) {
        return Some("it is UTF-32 text; save it as UTF-8".into());
    }
    if start.starts_with(&[0xFF, 0xFE]) || start.starts_with(&[0xFE, 0xFF]) {
        return Some("it is UTF-16 text; save it as UTF-8".into());
    }
    let at = memchr::memchr(0, start)?;
    // UTF-16 of ASCII text has a NUL in every other byte.
    let nuls = start.iter().filter(|&&b| b == 0).count();
    if start.len() >= 4 && nuls * 3 >= start.len() {
        return Some(format!(
            "it looks like UTF-16 text without a byte-order mark (a NUL byte at offset {at}); \
             save it as UTF-8"
        ));
    }
    Some(format!(
        "it is a binary file, not text (a NUL byte at offset {at})"
    ))
}

/// Reads a whole regular file that must be UTF-8 text ([`open_regular`], [`not_text`]).
///
/// # Errors
/// As [`open_regular`]; [`ErrorKind::InvalidData`] for a UTF-16 or binary file, or one that
/// is not UTF-8 (naming the byte offset).
pub fn read_text(path: &Path) -> std::io::Result<String> {
    let mut file = open_regular(path)?;
    let mut bytes = Vec::new();
    (&mut file).take(SNIFF as u64).read_to_end(&mut bytes)?;
    if let Some(why) = not_text(&bytes) {
        return Err(Error::new(ErrorKind::InvalidData, why));
    }
    file.read_to_end(&mut bytes)?;
    String::from_utf8(bytes).map_err(|e| {
        Error::new(
            ErrorKind::InvalidData,
            format!(
                "it is not UTF-8 text (an invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn text_is_told_from_utf16_and_binary() {
        assert_eq!(not_text(b"episode,step\n"), None);
        assert_eq!(not_text(b""), None);
        assert_eq!(
            not_text(b"\xFF\xFEe\0p\0").unwrap(),
            "it is UTF-16 text; save it as UTF-8"
        );
        assert!(
            not_text(b"e\0p\0i\0s\0")
                .unwrap()
                .starts_with("it looks like UTF-16 text without a byte-order mark")
        );
        assert_eq!(
            not_text(b"abc\0defghijklmnop").unwrap(),
            "it is a binary file, not text (a NUL byte at offset 3)"
        );
    }

    #[test]
    fn devices_and_folders_are_refused_before_reading() {
        let e = open_regular(Path::new("/dev/zero")).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidInput);
        assert_eq!(
            e.to_string(),
            "is a character device, not a regular file; give a file to read"
        );
        let e = read_text(Path::new("/")).unwrap_err();
        assert!(e.to_string().starts_with("is a folder, not"), "{e}");
    }

    #[test]
    fn each_kind_of_file_is_named() {
        let dir = std::env::temp_dir().join(format!("pamdp-kind-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("f");
        std::fs::write(&file, b"x").unwrap();
        let link = dir.join("l");
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink(&file, &link).unwrap();
        let kind = |p: &Path| file_kind(&std::fs::symlink_metadata(p).unwrap());
        assert_eq!(kind(&file), "a regular file");
        assert_eq!(kind(&dir), "a folder");
        assert_eq!(kind(&link), "a symbolic link");
        assert_eq!(kind(Path::new("/dev/null")), "a character device");
        // Followed, the link is its target.
        assert_eq!(
            file_kind(&std::fs::metadata(&link).unwrap()),
            "a regular file"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
