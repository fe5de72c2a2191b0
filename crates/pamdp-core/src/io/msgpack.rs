use std::io::{Read, Write};
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{Dataset, Error, Result};

/// The version of the MessagePack dataset format this build writes and reads.
pub const DATASET_FORMAT_VERSION: u32 = 1;
const MAGIC: &str = "parasym-dataset";

#[derive(Serialize)]
struct FileOut<'a> {
    format: &'static str,
    version: u32,
    dataset: &'a Dataset,
}

#[derive(Deserialize)]
struct FileIn {
    format: String,
    version: u32,
    dataset: Dataset,
}

/// Writes a dataset as MessagePack (with a format name and version), atomically.
///
/// # Errors
/// [`Error::Io`] or [`Error::Encoding`] naming the file.
pub fn write_msgpack(dataset: &Dataset, path: &Path) -> Result<()> {
    super::write_atomic(path, |w| write_msgpack_to(dataset, w, path))
}

/// Writes a dataset as MessagePack to any writer; `path` names it in errors.
///
/// # Errors
/// [`Error::Encoding`].
pub fn write_msgpack_to(dataset: &Dataset, w: &mut dyn Write, path: &Path) -> Result<()> {
    let file = FileOut {
        format: MAGIC,
        version: DATASET_FORMAT_VERSION,
        dataset,
    };
    rmp_serde::encode::write_named(w, &file).map_err(|e| Error::Encoding {
        path: path.into(),
        message: e.to_string(),
    })
}

/// Reads a MessagePack dataset file and checks it as thoroughly as a CSV file.
///
/// # Errors
/// [`Error::Io`]; [`Error::Encoding`] for a file that is not a parasym dataset or has another
/// version; [`Error::Format`] for inconsistent columns or a bad row.
pub fn read_msgpack(path: &Path) -> Result<Dataset> {
    let file = std::fs::File::open(path).map_err(|source| Error::Io {
        path: path.into(),
        source,
    })?;
    read_msgpack_from(std::io::BufReader::with_capacity(1 << 20, file), path)
}

/// Reads a MessagePack dataset from any reader; `path` names it in errors.
///
/// # Errors
/// As [`read_msgpack`].
pub fn read_msgpack_from<R: Read>(reader: R, path: &Path) -> Result<Dataset> {
    let enc = |message: String| Error::Encoding {
        path: path.into(),
        message,
    };
    let file: FileIn = rmp_serde::decode::from_read(reader).map_err(|e| enc(e.to_string()))?;
    if file.format != MAGIC {
        return Err(enc(format!(
            "not a parasym dataset (format `{}`)",
            file.format
        )));
    }
    if file.version != DATASET_FORMAT_VERSION {
        return Err(enc(format!(
            "dataset format version {} (this build reads {DATASET_FORMAT_VERSION})",
            file.version
        )));
    }
    file.dataset.validate(&path.display().to_string())?;
    Ok(file.dataset)
}
