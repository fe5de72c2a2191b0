use std::io::{BufRead, BufReader, Read, Write};
use std::path::Path;

use rayon::prelude::*;

use crate::dataset::DatasetBuilder;
use crate::{Dataset, Error, Result, Skill, SkillId, StateSpace, Transition};

/// At most this many bad rows are listed in one [`Error::BadRows`]; the rest are counted.
const MAX_REPORTED: usize = 100;
/// A header line longer than this is refused: the file is no dataset CSV (a binary file, or one
/// without line breaks).
const MAX_HEADER: u64 = 1 << 20;
/// The UTF-8 byte-order mark some editors write at the start of a file.
const BOM: &[u8] = b"\xEF\xBB\xBF";
/// Bytes read per block; each block's lines are parsed in parallel.
const BLOCK: usize = 1 << 22;

/// The columns of a dataset CSV file for a state space and skill list:
/// `episode, step, skill, theta0 … theta{M-1}, s.<var> …, s'.<var> …, reward, executed`,
/// where M is the widest Θ_o. A skill with m < M parameters leaves `theta{m}` onward empty.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CsvLayout {
    /// Column names in the order they are written.
    pub columns: Vec<String>,
    theta_width: usize,
    state_dim: usize,
}

impl CsvLayout {
    /// The layout for a state space and skill list.
    pub fn new(space: &StateSpace, skills: &[Skill]) -> Self {
        let theta_width = skills.iter().map(|s| s.parameters.dim()).max().unwrap_or(0);
        let mut columns: Vec<String> = vec!["episode".into(), "step".into(), "skill".into()];
        columns.extend((0..theta_width).map(|i| format!("theta{i}")));
        columns.extend(space.names().iter().map(|n| format!("s.{n}")));
        columns.extend(space.names().iter().map(|n| format!("s'.{n}")));
        columns.push("reward".into());
        columns.push("executed".into());
        Self {
            columns,
            theta_width,
            state_dim: space.dim(),
        }
    }
}

/// Writes a dataset as CSV, atomically (see [`super::write_atomic`]).
///
/// # Errors
/// [`Error::Io`] naming the file.
pub fn write_csv(dataset: &Dataset, path: &Path) -> Result<()> {
    super::write_atomic(path, |w| {
        write_csv_to(dataset, w).map_err(|source| Error::Io {
            path: path.into(),
            source,
        })
    })
}

/// Writes a dataset as CSV to any writer. Numbers are written in their shortest form that reads
/// back to the same bits.
///
/// # Errors
/// The writer's I/O errors.
pub fn write_csv_to(dataset: &Dataset, w: &mut dyn Write) -> std::io::Result<()> {
    let layout = CsvLayout::new(dataset.state_space(), dataset.skills());
    writeln!(w, "{}", layout.columns.join(","))?;
    let mut line = String::with_capacity(64 * layout.columns.len());
    for i in 0..dataset.len() {
        use std::fmt::Write as _;
        line.clear();
        let skill = dataset.skill_ids()[i];
        let info = &dataset.skills()[skill.index()];
        let _ = write!(
            line,
            "{},{},{}",
            dataset.episodes()[i],
            dataset.steps()[i],
            info.name
        );
        let theta = dataset.theta();
        for d in 0..layout.theta_width {
            line.push(',');
            if d < info.parameters.dim() {
                let _ = write!(line, "{:?}", theta[[i, d]]);
            }
        }
        for v in dataset
            .before()
            .row(i)
            .iter()
            .chain(dataset.after().row(i).iter())
        {
            let _ = write!(line, ",{v:?}");
        }
        let _ = write!(
            line,
            ",{:?},{}",
            dataset.rewards()[i],
            u8::from(dataset.executed()[i])
        );
        line.push('\n');
        w.write_all(line.as_bytes())?;
    }
    w.flush()
}

/// Reads a dataset CSV file against the state space and skills of its manifest, streaming, and
/// checks every row.
///
/// The dialect is RFC 4180 with a comma separator: fields may be quoted (`"…"`, with `""` for a
/// quote), but a quoted field may not hold a line break. Blank lines, a `\r` before each line
/// break and a UTF-8 byte-order mark at the start are ignored. Untrusted text quoted in an error
/// is cut to 40 characters.
///
/// # Errors
/// [`Error::Io`] for the file; [`Error::Format`] for a header that lacks a column or has an
/// unknown or repeated one, or is longer than 1 MiB; [`Error::BadRows`] listing each bad row (up
/// to 100) with its line and column, and the count of all bad rows.
pub fn read_csv(path: &Path, space: &StateSpace, skills: &[Skill]) -> Result<Dataset> {
    let file = super::open_regular(path).map_err(|source| Error::Io {
        path: path.into(),
        source,
    })?;
    read_csv_from(file, &path.display().to_string(), space, skills)
}

/// Reads a dataset CSV from any reader; `file` names it in errors.
///
/// The input is read in blocks of a few megabytes; the lines of each block are parsed in parallel
/// and appended in order, so memory stays bounded and the result does not depend on the thread
/// count.
///
/// # Errors
/// As [`read_csv`].
pub fn read_csv_from<R: Read>(
    reader: R,
    file: &str,
    space: &StateSpace,
    skills: &[Skill],
) -> Result<Dataset> {
    let layout = CsvLayout::new(space, skills);
    let io = |source: std::io::Error| Error::Io {
        path: file.into(),
        source,
    };
    let mut reader = BufReader::with_capacity(BLOCK, reader);
    // A UTF-16 or binary file is named for what it is, before its header is read as text.
    if let Some(why) = super::not_text(reader.fill_buf().map_err(io)?) {
        return Err(Error::Format {
            file: file.into(),
            message: format!("not a dataset CSV file: {why}"),
        });
    }
    let mut header_line = Vec::new();
    (&mut reader)
        .take(MAX_HEADER)
        .read_until(b'\n', &mut header_line)
        .map_err(io)?;
    if header_line.len() as u64 == MAX_HEADER && header_line.last() != Some(&b'\n') {
        return Err(Error::Format {
            file: file.into(),
            message: format!(
                "line 1: no line break in the first {MAX_HEADER} bytes; not a dataset CSV file"
            ),
        });
    }
    let header_bytes = header_line.strip_prefix(BOM).unwrap_or(&header_line);
    let header: Vec<String> = split_fields(trim_line(header_bytes))
        .map(|f| String::from_utf8_lossy(&f).trim().to_string())
        .collect();
    if header.iter().all(String::is_empty) {
        return Err(Error::Format {
            file: file.into(),
            message: "line 1: no header".into(),
        });
    }
    let map = map_header(&header, &layout, file)?;
    let ctx = Ctx {
        map: &map,
        header: &header,
        space,
        skills,
        file,
        m: layout.theta_width,
        n: layout.state_dim,
    };

    let mut builder = DatasetBuilder::new(space.clone(), skills.to_vec(), 0);
    let mut errors = Vec::new();
    let mut total_bad = 0usize;
    let mut next_line = 2u64;
    let mut buf: Vec<u8> = Vec::with_capacity(BLOCK + 4096);
    let mut eof = false;
    while !eof {
        // Fill the block, then cut it after its last complete line.
        let target = buf.len() + BLOCK;
        while buf.len() < target {
            let chunk = reader.fill_buf().map_err(io)?;
            if chunk.is_empty() {
                eof = true;
                break;
            }
            let take = chunk.len().min(target - buf.len());
            buf.extend_from_slice(&chunk[..take]);
            reader.consume(take);
        }
        let cut = if eof {
            buf.len()
        } else {
            memchr::memrchr(b'\n', &buf).map_or(0, |i| i + 1)
        };
        if cut == 0 {
            continue;
        }
        let block: Vec<u8> = buf.drain(..cut).collect();
        let pieces = split_block(&block, next_line, 4 * rayon::current_num_threads().max(1));
        next_line += memchr::memchr_iter(b'\n', &block).count() as u64;
        let parsed: Vec<Piece> = pieces
            .into_par_iter()
            .map(|(bytes, line)| ctx.parse_piece(bytes, line))
            .collect();
        for piece in parsed {
            total_bad += piece.bad;
            if total_bad == 0 {
                builder.append(piece.rows);
            }
            let room = MAX_REPORTED - errors.len();
            errors.extend(piece.errors.into_iter().take(room));
        }
    }
    if total_bad == 0 {
        Ok(builder.finish())
    } else {
        Err(Error::BadRows {
            file: file.into(),
            errors,
            total: total_bad,
        })
    }
}

/// Cuts a block of whole lines into about `parts` pieces at line breaks, each with the number of
/// its first line.
fn split_block(block: &[u8], first_line: u64, parts: usize) -> Vec<(&[u8], u64)> {
    let mut out = Vec::with_capacity(parts);
    let step = block.len().div_ceil(parts).max(1);
    let (mut start, mut line) = (0, first_line);
    while start < block.len() {
        let end = match memchr::memchr(b'\n', &block[(start + step).min(block.len())..]) {
            Some(i) if start + step < block.len() => start + step + i + 1,
            _ => block.len(),
        };
        let piece = &block[start..end];
        out.push((piece, line));
        line += memchr::memchr_iter(b'\n', piece).count() as u64;
        start = end;
    }
    out
}

fn trim_line(line: &[u8]) -> &[u8] {
    let line = line.strip_suffix(b"\n").unwrap_or(line);
    line.strip_suffix(b"\r").unwrap_or(line)
}

/// The fields of one line, unquoted.
fn split_fields(line: &[u8]) -> impl Iterator<Item = std::borrow::Cow<'_, [u8]>> {
    let mut rest = Some(line);
    std::iter::from_fn(move || {
        let s = rest?;
        if s.first() == Some(&b'"') {
            // A quoted field: up to the closing quote not followed by another.
            let mut value = Vec::new();
            let mut i = 1;
            while i < s.len() {
                if s[i] == b'"' {
                    if s.get(i + 1) == Some(&b'"') {
                        value.push(b'"');
                        i += 2;
                        continue;
                    }
                    break;
                }
                value.push(s[i]);
                i += 1;
            }
            let after = &s[(i + 1).min(s.len())..];
            rest = memchr::memchr(b',', after).map(|j| &after[j + 1..]);
            Some(std::borrow::Cow::Owned(value))
        } else {
            match memchr::memchr(b',', s) {
                Some(j) => {
                    rest = Some(&s[j + 1..]);
                    Some(std::borrow::Cow::Borrowed(&s[..j]))
                }
                None => {
                    rest = None;
                    Some(std::borrow::Cow::Borrowed(s))
                }
            }
        }
    })
}

/// Where each expected column sits in the file's header.
struct ColumnMap {
    episode: usize,
    step: usize,
    skill: usize,
    theta: Vec<usize>,
    before: Vec<usize>,
    after: Vec<usize>,
    reward: usize,
    executed: usize,
}

fn map_header(header: &[String], layout: &CsvLayout, file: &str) -> Result<ColumnMap> {
    let format = |message: String| Error::Format {
        file: file.into(),
        message,
    };
    let mut pos = vec![usize::MAX; layout.columns.len()];
    for (j, name) in header.iter().enumerate() {
        let k = layout
            .columns
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| {
                format(format!(
                    "line 1, column {}: unknown column `{}`",
                    j + 1,
                    super::clip(name)
                ))
            })?;
        if pos[k] != usize::MAX {
            return Err(format(format!(
                "line 1, column {}: column `{}` is repeated",
                j + 1,
                super::clip(name)
            )));
        }
        pos[k] = j;
    }
    if let Some(k) = pos.iter().position(|&p| p == usize::MAX) {
        return Err(format(format!(
            "line 1: missing column `{}`",
            layout.columns[k]
        )));
    }
    let m = layout.theta_width;
    let n = layout.state_dim;
    Ok(ColumnMap {
        episode: pos[0],
        step: pos[1],
        skill: pos[2],
        theta: pos[3..3 + m].to_vec(),
        before: pos[3 + m..3 + m + n].to_vec(),
        after: pos[3 + m + n..3 + m + 2 * n].to_vec(),
        reward: pos[3 + m + 2 * n],
        executed: pos[4 + m + 2 * n],
    })
}

/// What the parallel row parsers share.
struct Ctx<'a> {
    map: &'a ColumnMap,
    header: &'a [String],
    space: &'a StateSpace,
    skills: &'a [Skill],
    file: &'a str,
    m: usize,
    n: usize,
}

/// The rows of one piece of a block, its first bad rows, and the count of all its bad rows.
struct Piece {
    rows: DatasetBuilder,
    errors: Vec<Error>,
    bad: usize,
}

impl Ctx<'_> {
    fn parse_piece(&self, bytes: &[u8], first_line: u64) -> Piece {
        let mut piece = Piece {
            rows: DatasetBuilder::new(self.space.clone(), self.skills.to_vec(), 0),
            errors: Vec::new(),
            bad: 0,
        };
        let mut fields: Vec<std::borrow::Cow<'_, [u8]>> = Vec::with_capacity(self.header.len());
        let mut row = RowBuf::new_row(self.m, self.n);
        for (k, raw) in bytes.split_inclusive(|&b| b == b'\n').enumerate() {
            let line = trim_line(raw);
            if line.iter().all(u8::is_ascii_whitespace) {
                continue;
            }
            fields.clear();
            fields.extend(split_fields(line));
            let line_no = first_line + k as u64;
            match row.parse(&fields, self, line_no) {
                Ok(()) if piece.bad == 0 => piece.rows.push_unchecked(&row),
                // Once a row is bad the data is refused; later rows are only checked.
                Ok(()) => {}
                Err(e) => {
                    piece.bad += 1;
                    if piece.errors.len() < MAX_REPORTED {
                        piece.errors.push(e);
                    }
                }
            }
        }
        piece
    }

    fn err(&self, line: u64, column: usize, message: String) -> Error {
        Error::Row {
            file: self.file.into(),
            line,
            column: column + 1,
            field: self
                .header
                .get(column)
                .map(|h| super::clip(h).into_owned())
                .unwrap_or_default(),
            message,
        }
    }
}

/// One parsed row, reused across rows to avoid allocation.
type RowBuf = Transition;

impl Transition {
    fn new_row(m: usize, n: usize) -> Self {
        Self {
            episode: 0,
            step: 0,
            skill: SkillId(0),
            theta: vec![0.0; m],
            before: vec![0.0; n],
            after: vec![0.0; n],
            reward: 0.0,
            executed: false,
        }
    }

    fn parse(
        &mut self,
        fields: &[std::borrow::Cow<'_, [u8]>],
        ctx: &Ctx<'_>,
        line: u64,
    ) -> Result<()> {
        let width = ctx.header.len();
        let err = |column: usize, message: String| ctx.err(line, column, message);
        if fields.len() != width {
            let what = if fields.len() < width {
                "missing"
            } else {
                "extra"
            };
            return Err(err(
                fields.len().min(width),
                format!(
                    "{what} column(s): {} field(s), the header has {width}",
                    fields.len()
                ),
            ));
        }
        let text = |j: usize| {
            std::str::from_utf8(&fields[j])
                .map(str::trim)
                .map_err(|_| err(j, "not UTF-8".into()))
        };
        let int = |j: usize| -> Result<u64> {
            let t = text(j)?;
            t.parse::<u64>().map_err(|_| {
                err(
                    j,
                    format!("`{}` is not a non-negative integer", super::clip(t)),
                )
            })
        };
        let real = |j: usize| -> Result<f64> {
            let t = text(j)?;
            let v = t
                .parse::<f64>()
                .map_err(|_| err(j, format!("`{}` is not a number", super::clip(t))))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(err(j, format!("`{}` is not finite", super::clip(t))))
            }
        };
        let map = ctx.map;
        self.episode = int(map.episode)?;
        self.step =
            u32::try_from(int(map.step)?).map_err(|_| err(map.step, "step is too large".into()))?;
        let name = text(map.skill)?;
        let k = ctx
            .skills
            .iter()
            .position(|s| s.name == name)
            .ok_or_else(|| err(map.skill, format!("unknown skill `{}`", super::clip(name))))?;
        self.skill = SkillId(k as u32);
        let params = &ctx.skills[k].parameters;
        for (d, &j) in map.theta.iter().enumerate() {
            let t = text(j)?;
            if d < params.dim() {
                if t.is_empty() {
                    return Err(err(
                        j,
                        format!("skill `{name}` needs θ[{d}] ({})", params.names()[d]),
                    ));
                }
                let v = real(j)?;
                let (lo, hi) = (params.bounds().lower()[d], params.bounds().upper()[d]);
                if !(lo <= v && v <= hi) {
                    return Err(err(
                        j,
                        format!("θ[{d}] = {v} of skill `{name}` lies outside [{lo}, {hi}]"),
                    ));
                }
                self.theta[d] = v;
            } else if !t.is_empty() {
                let has = if params.dim() == 0 {
                    "takes no θ".to_string()
                } else {
                    format!("has only {} θ dimension(s)", params.dim())
                };
                return Err(err(j, format!("a θ is given but skill `{name}` {has}")));
            } else {
                self.theta[d] = 0.0;
            }
        }
        for (v, &j) in self.before.iter_mut().zip(&map.before) {
            *v = real(j)?;
        }
        for (v, &j) in self.after.iter_mut().zip(&map.after) {
            *v = real(j)?;
        }
        self.reward = real(map.reward)?;
        self.executed = match text(map.executed)? {
            "1" | "true" | "True" | "TRUE" => true,
            "0" | "false" | "False" | "FALSE" => false,
            t => {
                return Err(err(
                    map.executed,
                    format!("`{}` is not a boolean (1, 0, true, false)", super::clip(t)),
                ));
            }
        };
        Ok(())
    }
}
