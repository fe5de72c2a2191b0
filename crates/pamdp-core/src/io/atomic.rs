use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::{Error, Result};

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes a file all at once or not at all: `write` fills a temporary file beside `path`, which
/// is renamed over `path` only when `write` succeeded and the data reached the disk. On any error
/// the temporary file is removed and `path` is left as it was.
///
/// # Errors
/// [`Error::Io`] naming `path`, or whatever `write` returns.
pub fn write_atomic<F>(path: &Path, write: F) -> Result<()>
where
    F: FnOnce(&mut dyn Write) -> Result<()>,
{
    let tmp = temp_path(path);
    let result = (|| {
        let file = File::create(&tmp).map_err(io_err(path))?;
        let mut out = BufWriter::new(file);
        write(&mut out)?;
        let file = out.into_inner().map_err(|e| Error::Io {
            path: path.into(),
            source: e.into_error(),
        })?;
        file.sync_all().map_err(io_err(path))?;
        fs::rename(&tmp, path).map_err(io_err(path))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Writes `bytes` to `path` all at once or not at all (see [`write_atomic`]).
///
/// # Errors
/// [`Error::Io`] naming `path`.
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic(path, |w| w.write_all(bytes).map_err(io_err(path)))
}

/// Encodes `value` as MessagePack (named fields) into `w`. When the writer fails, the
/// operating system's error is returned as [`Error::Io`] naming `path` (a full disk says `No
/// space left on device`), not the encoder's summary of it.
///
/// # Errors
/// [`Error::Io`] for a write error, [`Error::Encoding`] for a value the encoder refuses.
pub fn encode_msgpack<T: serde::Serialize + ?Sized>(
    w: &mut dyn Write,
    value: &T,
    path: &Path,
) -> Result<()> {
    /// A writer that keeps the first I/O error it met.
    struct Keep<'a> {
        inner: &'a mut dyn Write,
        error: Option<std::io::Error>,
    }
    impl Keep<'_> {
        fn keep(&mut self, e: std::io::Error) -> std::io::Error {
            let copy = std::io::Error::new(e.kind(), e.to_string());
            self.error.get_or_insert(e);
            copy
        }
    }
    impl Write for Keep<'_> {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.inner.write(buf).map_err(|e| self.keep(e))
        }
        fn flush(&mut self) -> std::io::Result<()> {
            self.inner.flush().map_err(|e| self.keep(e))
        }
    }
    let mut keep = Keep {
        inner: w,
        error: None,
    };
    let encoded = rmp_serde::encode::write_named(&mut keep, value);
    match (encoded, keep.error) {
        (_, Some(source)) => Err(Error::Io {
            path: path.to_path_buf(),
            source,
        }),
        (Err(e), None) => Err(Error::Encoding {
            path: path.to_path_buf(),
            message: e.to_string(),
        }),
        (Ok(()), None) => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// A disk that is full after `room` bytes.
    struct Full {
        room: usize,
    }
    impl Write for Full {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if self.room == 0 {
                return Err(std::io::Error::from_raw_os_error(28));
            }
            let n = buf.len().min(self.room);
            self.room -= n;
            Ok(n)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_full_disk_is_named_as_such() {
        let value: Vec<String> = (0..100).map(|i| format!("value {i}")).collect();
        let e = encode_msgpack(&mut Full { room: 50 }, &value, Path::new("m.msgpack")).unwrap_err();
        assert!(matches!(&e, Error::Io { source, .. } if source.raw_os_error() == Some(28)));
        assert!(
            e.to_string()
                .starts_with("m.msgpack: No space left on device"),
            "{e}"
        );
        // Writing to /dev/full, the kernel's full disk, says the same.
        let mut full = fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let e = encode_msgpack(&mut full, &value, Path::new("m.msgpack")).unwrap_err();
        assert!(e.to_string().contains("No space left on device"), "{e}");
    }
}
