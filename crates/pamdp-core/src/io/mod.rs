//! Dataset files: CSV for people, MessagePack for speed, and a JSON manifest naming the state
//! variables and skills. Every writer goes through [`write_atomic`], so a failed write leaves no
//! partial file behind. The layout is documented in `docs/dataset-format.md`.

mod atomic;
mod check;
mod csv;
mod dataset_file;
mod input;
mod manifest;
mod msgpack;

pub use self::atomic::{encode_msgpack, write_atomic, write_bytes_atomic};
pub use self::check::{Head, check_head, check_spaces, check_theta_range, clip, clip_to};
pub use self::csv::{CsvLayout, read_csv, read_csv_from, write_csv, write_csv_to};
pub use self::dataset_file::{DatasetFormat, read_dataset};
pub use self::input::{file_kind, not_text, open_regular, read_regular, read_text};
pub use self::manifest::{Manifest, ManifestParameter, ManifestSkill};
pub use self::msgpack::{
    DATASET_FORMAT_VERSION, read_msgpack, read_msgpack_from, write_msgpack, write_msgpack_to,
};
