//! Model files: a learned model ([`Learned`]) in MessagePack with a format name and version,
//! written atomically.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::pipeline::{Error, Learned};

/// The model-file format version this build writes and reads.
pub const MODEL_FORMAT_VERSION: u32 = 1;
const MAGIC: &str = "parasym-model";

#[derive(Serialize)]
struct Out<'a> {
    format: &'static str,
    version: u32,
    model: &'a Learned,
}

#[derive(Deserialize)]
struct In {
    format: String,
    version: u32,
    model: Learned,
}

/// Saves a learned model.
///
/// # Errors
/// [`Error::Core`] with the file's I/O or encoding error.
pub fn save(learned: &Learned, path: &Path) -> Result<(), Error> {
    pamdp_core::io::write_atomic(path, |w| {
        rmp_serde::encode::write_named(
            w,
            &Out {
                format: MAGIC,
                version: MODEL_FORMAT_VERSION,
                model: learned,
            },
        )
        .map_err(|e| pamdp_core::Error::Encoding {
            path: path.into(),
            message: e.to_string(),
        })
    })?;
    Ok(())
}

/// Loads a learned model, refusing another kind of file or another version.
///
/// # Errors
/// [`Error::Core`] naming the file.
pub fn load(path: &Path) -> Result<Learned, Error> {
    let enc = |message: String| {
        Error::Core(pamdp_core::Error::Encoding {
            path: path.into(),
            message,
        })
    };
    let bytes = std::fs::read(path).map_err(|source| {
        Error::Core(pamdp_core::Error::Io {
            path: path.into(),
            source,
        })
    })?;
    let file: In = rmp_serde::from_slice(&bytes).map_err(|e| enc(e.to_string()))?;
    if file.format != MAGIC {
        return Err(enc(format!(
            "not a parasym model (format `{}`)",
            file.format
        )));
    }
    if file.version != MODEL_FORMAT_VERSION {
        return Err(enc(format!(
            "model format version {} (this build reads {MODEL_FORMAT_VERSION})",
            file.version
        )));
    }
    Ok(file.model)
}
