use std::io::{Read, Write};
use std::path::Path;

use serde::de::{self, Deserializer, Visitor};
use serde::ser::Serializer;
use serde::{Deserialize, Serialize};

use crate::dataset::Columns;
use crate::{Dataset, Error, Result, Skill, SkillId, StateSpace};

/// The version of the MessagePack dataset format this build writes and reads.
pub const DATASET_FORMAT_VERSION: u32 = 1;
const MAGIC: &str = "parasym-dataset";

/// A column of fixed-width numbers stored as one MessagePack `bin` of little-endian bytes, so
/// reading a million rows is a copy, not a million decoder calls.
struct Column<T>(Vec<T>);

trait Le: Sized + Copy {
    const WIDTH: usize;
    fn put(self, out: &mut Vec<u8>);
    fn get(bytes: &[u8]) -> Self;
}

macro_rules! le {
    ($($t:ty),*) => {$(
        impl Le for $t {
            const WIDTH: usize = std::mem::size_of::<$t>();
            fn put(self, out: &mut Vec<u8>) { out.extend_from_slice(&self.to_le_bytes()); }
            fn get(bytes: &[u8]) -> Self {
                let mut a = [0u8; std::mem::size_of::<$t>()];
                a.copy_from_slice(bytes);
                <$t>::from_le_bytes(a)
            }
        }
    )*};
}
le!(u8, u32, u64, f64);

impl<T: Le> Serialize for Column<T> {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut bytes = Vec::with_capacity(self.0.len() * T::WIDTH);
        for &v in &self.0 {
            v.put(&mut bytes);
        }
        s.serialize_bytes(&bytes)
    }
}

impl<'de, T: Le> Deserialize<'de> for Column<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<T: Le> Visitor<'_> for V<T> {
            type Value = Column<T>;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "a byte string of {}-byte numbers", T::WIDTH)
            }
            fn visit_bytes<E: de::Error>(self, b: &[u8]) -> std::result::Result<Self::Value, E> {
                if !b.len().is_multiple_of(T::WIDTH) {
                    return Err(E::custom(format!(
                        "{} bytes is not a whole number of {}-byte values",
                        b.len(),
                        T::WIDTH
                    )));
                }
                Ok(Column(b.chunks_exact(T::WIDTH).map(T::get).collect()))
            }
            fn visit_byte_buf<E: de::Error>(
                self,
                b: Vec<u8>,
            ) -> std::result::Result<Self::Value, E> {
                self.visit_bytes(&b)
            }
        }
        d.deserialize_bytes(V(std::marker::PhantomData))
    }
}

#[derive(Serialize, Deserialize)]
struct Wire {
    format: String,
    version: u32,
    state_space: StateSpace,
    skills: Vec<Skill>,
    episode: Column<u64>,
    step: Column<u32>,
    skill: Column<u32>,
    theta: Column<f64>,
    before: Column<f64>,
    after: Column<f64>,
    reward: Column<f64>,
    executed: Column<u8>,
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
/// [`Error::Io`] with the writer's own error (a full disk: `No space left on device`);
/// [`Error::Encoding`].
pub fn write_msgpack_to(dataset: &Dataset, w: &mut dyn Write, path: &Path) -> Result<()> {
    let flat = |a: ndarray::ArrayView2<'_, f64>| Column(a.iter().copied().collect());
    let wire = Wire {
        format: MAGIC.into(),
        version: DATASET_FORMAT_VERSION,
        state_space: dataset.state_space().clone(),
        skills: dataset.skills().to_vec(),
        episode: Column(dataset.episodes().to_vec()),
        step: Column(dataset.steps().to_vec()),
        skill: Column(dataset.skill_ids().iter().map(|s| s.0).collect()),
        theta: flat(dataset.theta()),
        before: flat(dataset.before()),
        after: flat(dataset.after()),
        reward: Column(dataset.rewards().to_vec()),
        executed: Column(dataset.executed().iter().map(|&e| u8::from(e)).collect()),
    };
    super::encode_msgpack(w, &wire, path)
}

/// Reads a MessagePack dataset file and checks it as thoroughly as a CSV file.
///
/// The format name and version are read first, so a file of another kind (empty, text, a model,
/// another version) is refused for what it is not before its body is decoded. After decoding,
/// the state space and skills are checked ([`super::check_spaces`]) and then every row.
///
/// # Errors
/// [`Error::Io`]; [`Error::Encoding`] for a file that is not a parasym dataset, has another
/// version or a body that does not decode; [`Error::Format`] for inconsistent spaces, columns or
/// a bad row.
pub fn read_msgpack(path: &Path) -> Result<Dataset> {
    let bytes = super::read_regular(path).map_err(|source| Error::Io {
        path: path.into(),
        source,
    })?;
    from_bytes(&bytes, path)
}

/// Reads a MessagePack dataset from any reader; `path` names it in errors.
///
/// # Errors
/// As [`read_msgpack`].
pub fn read_msgpack_from<R: Read>(mut reader: R, path: &Path) -> Result<Dataset> {
    let mut bytes = Vec::new();
    reader.read_to_end(&mut bytes).map_err(|source| Error::Io {
        path: path.into(),
        source,
    })?;
    from_bytes(&bytes, path)
}

fn from_bytes(bytes: &[u8], path: &Path) -> Result<Dataset> {
    let enc = |message: String| Error::Encoding {
        path: path.into(),
        message,
    };
    super::check::check_head(bytes, MAGIC, u64::from(DATASET_FORMAT_VERSION)).map_err(enc)?;
    let w: Wire = rmp_serde::from_slice(bytes)
        .map_err(|e| enc(format!("a parasym dataset whose body does not decode: {e}")))?;
    from_wire(w, path)
}

fn from_wire(w: Wire, path: &Path) -> Result<Dataset> {
    let enc = |message: String| Error::Encoding {
        path: path.into(),
        message,
    };
    if w.format != MAGIC {
        return Err(enc(format!(
            "not a parasym dataset (format `{}`)",
            w.format
        )));
    }
    if w.version != DATASET_FORMAT_VERSION {
        return Err(enc(format!(
            "dataset format version {} (this build reads {DATASET_FORMAT_VERSION})",
            w.version
        )));
    }
    let executed = w
        .executed
        .0
        .iter()
        .map(|&b| match b {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(enc(format!("`executed` holds {b}, not 0 or 1"))),
        })
        .collect::<Result<Vec<bool>>>()?;
    let columns = Columns {
        episode: w.episode.0,
        step: w.step.0,
        skill: w.skill.0.into_iter().map(SkillId).collect(),
        theta: w.theta.0,
        before: w.before.0,
        after: w.after.0,
        reward: w.reward.0,
        executed,
    };
    Dataset::from_columns(
        &path.display().to_string(),
        w.state_space,
        w.skills,
        columns,
    )
}
