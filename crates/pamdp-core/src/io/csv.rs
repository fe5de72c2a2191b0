use std::io::{Read, Write};
use std::path::Path;

use crate::dataset::DatasetBuilder;
use crate::{Dataset, Error, Result, Skill, SkillId, StateSpace};

/// At most this many bad rows are listed in one [`Error::BadRows`]; reading stops there.
const MAX_REPORTED: usize = 100;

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
/// # Errors
/// [`Error::Io`] for the file; [`Error::Format`] for a header that lacks a column or has an
/// unknown or repeated one; [`Error::BadRows`] listing each bad row (up to 100) with its line
/// and column.
pub fn read_csv(path: &Path, space: &StateSpace, skills: &[Skill]) -> Result<Dataset> {
    let file = std::fs::File::open(path).map_err(|source| Error::Io {
        path: path.into(),
        source,
    })?;
    read_csv_from(
        std::io::BufReader::with_capacity(1 << 20, file),
        &path.display().to_string(),
        space,
        skills,
    )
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

fn map_header(header: &csv::StringRecord, layout: &CsvLayout, file: &str) -> Result<ColumnMap> {
    let format = |message: String| Error::Format {
        file: file.into(),
        message,
    };
    let mut pos = vec![usize::MAX; layout.columns.len()];
    for (j, name) in header.iter().enumerate() {
        let name = name.trim();
        let k = layout
            .columns
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| format(format!("line 1, column {}: unknown column `{name}`", j + 1)))?;
        if pos[k] != usize::MAX {
            return Err(format(format!(
                "line 1, column {}: column `{name}` is repeated",
                j + 1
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

/// Reads a dataset CSV from any reader; `file` names it in errors.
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
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .from_reader(reader);
    let header = rdr
        .headers()
        .map_err(|e| Error::Format {
            file: file.into(),
            message: e.to_string(),
        })?
        .clone();
    let map = map_header(&header, &layout, file)?;
    let mut builder = DatasetBuilder::new(space.clone(), skills.to_vec(), 0);
    let mut errors = Vec::new();
    let mut record = csv::ByteRecord::new();
    let mut row = RowBuf::new(layout.theta_width, layout.state_dim);
    loop {
        match rdr.read_byte_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => {
                let line = e.position().map(|p| p.line()).unwrap_or(0);
                errors.push(Error::Row {
                    file: file.into(),
                    line,
                    column: 0,
                    field: String::new(),
                    message: e.to_string(),
                });
                break;
            }
        }
        let line = record.position().map(|p| p.line()).unwrap_or(0);
        let err = |column: usize, message: String| Error::Row {
            file: file.into(),
            line,
            column: column + 1,
            field: header.get(column).unwrap_or("").to_string(),
            message,
        };
        match row.parse(&record, &map, header.len(), skills, &err) {
            Ok(()) => builder.push_unchecked(
                row.episode,
                row.step,
                row.skill,
                &row.theta[..skills[row.skill.index()].parameters.dim()],
                &row.before,
                &row.after,
                row.reward,
                row.executed,
            ),
            Err(e) => {
                errors.push(e);
                if errors.len() >= MAX_REPORTED {
                    break;
                }
            }
        }
    }
    if errors.is_empty() {
        Ok(builder.finish())
    } else {
        Err(Error::BadRows {
            file: file.into(),
            errors,
        })
    }
}

/// One parsed row, reused across rows to avoid allocation.
struct RowBuf {
    episode: u64,
    step: u32,
    skill: SkillId,
    theta: Vec<f64>,
    before: Vec<f64>,
    after: Vec<f64>,
    reward: f64,
    executed: bool,
}

impl RowBuf {
    fn new(m: usize, n: usize) -> Self {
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
        record: &csv::ByteRecord,
        map: &ColumnMap,
        width: usize,
        skills: &[Skill],
        err: &dyn Fn(usize, String) -> Error,
    ) -> Result<()> {
        if record.len() != width {
            let what = if record.len() < width {
                "missing"
            } else {
                "extra"
            };
            return Err(err(
                record.len().min(width),
                format!(
                    "{what} column(s): {} field(s), the header has {width}",
                    record.len()
                ),
            ));
        }
        let text = |j: usize| {
            std::str::from_utf8(&record[j])
                .map(str::trim)
                .map_err(|_| err(j, "not UTF-8".into()))
        };
        let int = |j: usize| -> Result<u64> {
            let t = text(j)?;
            t.parse::<u64>()
                .map_err(|_| err(j, format!("`{t}` is not a non-negative integer")))
        };
        let real = |j: usize| -> Result<f64> {
            let t = text(j)?;
            let v = t
                .parse::<f64>()
                .map_err(|_| err(j, format!("`{t}` is not a number")))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(err(j, format!("`{t}` is not finite")))
            }
        };
        self.episode = int(map.episode)?;
        self.step =
            u32::try_from(int(map.step)?).map_err(|_| err(map.step, "step is too large".into()))?;
        let name = text(map.skill)?;
        let k = skills
            .iter()
            .position(|s| s.name == name)
            .ok_or_else(|| err(map.skill, format!("unknown skill `{name}`")))?;
        self.skill = SkillId(k as u32);
        let params = &skills[k].parameters;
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
                    format!("`{t}` is not a boolean (1, 0, true, false)"),
                ));
            }
        };
        Ok(())
    }
}
