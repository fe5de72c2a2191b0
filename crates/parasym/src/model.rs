//! Model files: a learned model ([`Learned`]) in MessagePack with a format name and version,
//! written atomically.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::pipeline::{Error, Learned};

mod validate;

pub use self::validate::{PROBABILITY_ROUNDING, validate};

/// The model-file format version this build writes and reads.
pub const MODEL_FORMAT_VERSION: u32 = 1;
const MAGIC: &str = "parasym-model";

#[derive(Serialize)]
struct Out<'a> {
    format: &'static str,
    version: u32,
    model: &'a Learned,
}

/// The body of a model file; its format name and version were checked before it is decoded.
#[derive(Deserialize)]
struct In {
    model: Learned,
}

/// Saves a learned model.
///
/// # Errors
/// [`Error::Core`] with the file's I/O or encoding error.
pub fn save(learned: &Learned, path: &Path) -> Result<(), Error> {
    pamdp_core::io::write_atomic(path, |w| {
        pamdp_core::io::encode_msgpack(
            w,
            &Out {
                format: MAGIC,
                version: MODEL_FORMAT_VERSION,
                model: learned,
            },
            path,
        )
    })?;
    Ok(())
}

/// Loads a learned model, refusing another kind of file or another version, and checking that
/// every index and length in it agrees ([`validate`]).
///
/// The format name and version are read before the body, so an empty file, a text file, a
/// dataset or another version is named for what it is not.
///
/// # Errors
/// [`Error::Core`] naming the file: [`pamdp_core::Error::Io`];
/// [`pamdp_core::Error::Encoding`] for a file that is not a parasym model of this version or
/// whose body does not decode; [`pamdp_core::Error::Format`] for parts that disagree.
pub fn load(path: &Path) -> Result<Learned, Error> {
    let bytes = pamdp_core::io::read_regular(path).map_err(|source| {
        Error::Core(pamdp_core::Error::Io {
            path: path.into(),
            source,
        })
    })?;
    from_bytes(&bytes, &path.display().to_string())
}

/// Reads a model from the bytes of a model file; `file` names it in errors. The checks of
/// [`load`] (the format name and version first, then the body, then [`validate`]).
///
/// # Errors
/// As [`load`], without the I/O error.
pub fn from_bytes(bytes: &[u8], file: &str) -> Result<Learned, Error> {
    let enc = |message: String| {
        Error::Core(pamdp_core::Error::Encoding {
            path: file.into(),
            message,
        })
    };
    pamdp_core::io::check_head(bytes, MAGIC, u64::from(MODEL_FORMAT_VERSION)).map_err(enc)?;
    let decoded: In = rmp_serde::from_slice(bytes)
        .map_err(|e| enc(format!("a parasym model whose body does not decode: {e}")))?;
    validate(&decoded.model, file)?;
    Ok(decoded.model)
}
