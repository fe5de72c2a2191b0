//! Checks shared by the file readers: the spaces a decoded file carries, the format name and
//! version at the head of a MessagePack file, and short echoes of untrusted text.

use std::borrow::Cow;

use crate::{Error, ParameterSpace, Result, Skill, StateSpace, ThetaRange};

/// Untrusted text is echoed in messages up to this many characters.
const ECHO_CHARS: usize = 40;

/// `text` cut to its first 40 characters, with `…` when something was cut, so that a message
/// about a binary file or a huge field stays one short line.
pub fn clip(text: &str) -> Cow<'_, str> {
    clip_to(text, ECHO_CHARS)
}

/// `text` cut to its first `chars` characters, with `…` when something was cut.
pub fn clip_to(text: &str, chars: usize) -> Cow<'_, str> {
    match text.char_indices().nth(chars) {
        None => Cow::Borrowed(text),
        Some((at, _)) => Cow::Owned(format!("{}…", &text[..at])),
    }
}

/// Checks a state space and skill list decoded from a file (where no constructor ran): names
/// non-empty and distinct, each skill's name fit for PPDDL and CSV, as many θ bounds as θ names,
/// finite bounds with lower ≤ upper, and at least one skill.
///
/// # Errors
/// [`Error::Format`] naming `file` and the first entry at fault.
pub fn check_spaces(file: &str, space: &StateSpace, skills: &[Skill]) -> Result<()> {
    let bad = |message: String| Error::Format {
        file: file.into(),
        message,
    };
    StateSpace::new(space.names().iter().map(|n| n.as_str()))
        .map_err(|e| bad(format!("state space: {e}")))?;
    if skills.is_empty() {
        return Err(bad("the skill list is empty".into()));
    }
    for (i, s) in skills.iter().enumerate() {
        let p = &s.parameters;
        let name = clip(&s.name);
        let (names, lower, upper) = (
            p.names().len(),
            p.bounds().lower().len(),
            p.bounds().upper().len(),
        );
        if lower != names || upper != names {
            return Err(bad(format!(
                "skill {i} (`{name}`): {names} θ name(s) but {lower} lower and {upper} upper \
                 bound(s)"
            )));
        }
        ParameterSpace::new(
            p.names()
                .iter()
                .zip(p.bounds().lower())
                .zip(p.bounds().upper())
                .map(|((n, &lo), &hi)| (n.as_str(), lo, hi)),
        )
        .map_err(|e| bad(format!("skill {i} (`{name}`): {e}")))?;
        Skill::new(s.name.as_str(), ParameterSpace::none())
            .map_err(|e| bad(format!("skill {i}: {e}")))?;
        if skills[..i].iter().any(|k| k.name == s.name) {
            return Err(bad(format!("skill {i}: the name `{name}` is repeated")));
        }
    }
    Ok(())
}

/// Checks a θ range decoded from a file against the parameter space it must lie in: as many
/// lower as upper bounds, as many as Θ_o has dimensions, finite, lower ≤ upper, inside Θ_o.
///
/// # Errors
/// A message saying what is wrong (the caller names the file and the entry).
pub fn check_theta_range(
    range: &ThetaRange,
    space: &ParameterSpace,
) -> std::result::Result<(), String> {
    let (lo, hi) = (range.lower(), range.upper());
    if lo.len() != hi.len() || lo.len() != space.dim() {
        return Err(format!(
            "θ range has {} lower and {} upper bound(s); the skill has {} θ dimension(s)",
            lo.len(),
            hi.len(),
            space.dim()
        ));
    }
    ThetaRange::new(lo.to_vec(), hi.to_vec()).map_err(|e| e.to_string())?;
    if !space.bounds().contains_range(range) {
        return Err(format!(
            "θ range {range} lies outside Θ_o {}",
            space.bounds()
        ));
    }
    Ok(())
}

/// The format name and version at the head of a parasym MessagePack file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Head {
    /// The format name, e.g. `parasym-dataset`.
    pub format: String,
    /// The format version.
    pub version: u64,
}

/// Reads the format name and version that head every parasym MessagePack file (a map whose
/// first two entries are `format` and `version`), without decoding the rest, and checks them
/// against `format` and `version`. A file that is empty, text, another MessagePack value or
/// another parasym format is named for what it is not.
///
/// # Errors
/// A message saying what the file is not (the caller names the file).
pub fn check_head(bytes: &[u8], format: &str, version: u64) -> std::result::Result<(), String> {
    let what = format.strip_prefix("parasym-").unwrap_or(format);
    let not = |why: String| format!("not a parasym {what} file: {why}");
    let head = match read_head(bytes) {
        Ok(h) => h,
        Err(why) => return Err(not(why)),
    };
    if head.format != format {
        return Err(not(format!(
            "its format is `{}`, not `{format}`",
            clip(&head.format)
        )));
    }
    if head.version != version {
        return Err(format!(
            "{what} format version {} (this build reads version {version})",
            head.version
        ));
    }
    Ok(())
}

fn read_head(bytes: &[u8]) -> std::result::Result<Head, String> {
    let Some(&first) = bytes.first() else {
        return Err("the file is empty".into());
    };
    let mut r = Cursor { bytes, at: 0 };
    let entries = match first {
        0x80..=0x8f => {
            r.at = 1;
            u64::from(first & 0x0f)
        }
        0xde => {
            r.at = 1;
            r.uint(2)?
        }
        0xdf => {
            r.at = 1;
            r.uint(4)?
        }
        _ => {
            let looks_text = bytes
                .iter()
                .take(64)
                .all(|&b| b.is_ascii_graphic() || b.is_ascii_whitespace() || b >= 0x80);
            return Err(if looks_text {
                let text = String::from_utf8_lossy(&bytes[..bytes.len().min(64)]).into_owned();
                let line = text.lines().next().unwrap_or_default().to_string();
                format!("it is text, not MessagePack (it begins `{}`)", clip(&line))
            } else {
                let shown: Vec<String> = bytes.iter().take(8).map(|b| format!("{b:02x}")).collect();
                format!(
                    "it is not a MessagePack map (it begins with the bytes {})",
                    shown.join(" ")
                )
            });
        }
    };
    if entries < 2 {
        return Err("it is a MessagePack map without `format` and `version`".into());
    }
    let key = r.str()?;
    if key != b"format" {
        return Err(format!(
            "its first key is `{}`, not `format`",
            clip(&String::from_utf8_lossy(key))
        ));
    }
    let format = String::from_utf8_lossy(r.str()?).into_owned();
    let key = r.str()?;
    if key != b"version" {
        return Err(format!(
            "its second key is `{}`, not `version`",
            clip(&String::from_utf8_lossy(key))
        ));
    }
    let version = r.int()?;
    Ok(Head { format, version })
}

struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize) -> std::result::Result<&'a [u8], String> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        match end {
            Some(end) => {
                let s = &self.bytes[self.at..end];
                self.at = end;
                Ok(s)
            }
            None => Err("the file ends inside its header".into()),
        }
    }

    fn uint(&mut self, width: usize) -> std::result::Result<u64, String> {
        Ok(self
            .take(width)?
            .iter()
            .fold(0u64, |acc, &b| (acc << 8) | u64::from(b)))
    }

    fn str(&mut self) -> std::result::Result<&'a [u8], String> {
        let marker = self.take(1)?[0];
        let len = match marker {
            0xa0..=0xbf => u64::from(marker & 0x1f),
            0xd9 => self.uint(1)?,
            0xda => self.uint(2)?,
            0xdb => self.uint(4)?,
            _ => {
                return Err(format!(
                    "a header entry is not a string (marker {marker:#04x})"
                ));
            }
        };
        let len = usize::try_from(len).map_err(|_| "a header string is too long".to_string())?;
        self.take(len)
    }

    fn int(&mut self) -> std::result::Result<u64, String> {
        let marker = self.take(1)?[0];
        match marker {
            0x00..=0x7f => Ok(u64::from(marker)),
            0xcc => self.uint(1),
            0xcd => self.uint(2),
            0xce => self.uint(4),
            0xcf => self.uint(8),
            _ => Err(format!(
                "its `version` is not a non-negative integer (marker {marker:#04x})"
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn clip_cuts_long_text_at_a_character_boundary() {
        assert_eq!(clip("short"), "short");
        let long = "é".repeat(100);
        let c = clip(&long);
        assert_eq!(c.chars().count(), 41);
        assert!(c.ends_with('…'));
    }

    #[test]
    fn heads_say_what_a_file_is_not() {
        let msg = |b: &[u8]| check_head(b, "parasym-dataset", 1).unwrap_err();
        assert_eq!(msg(b""), "not a parasym dataset file: the file is empty");
        assert!(
            msg(b"episode,step\n1,2\n")
                .contains("it is text, not MessagePack (it begins `episode,step`)")
        );
        assert!(
            msg(&[0x93, 1, 2, 3])
                .contains("not a MessagePack map (it begins with the bytes 93 01 02 03)")
        );
        // {format: "parasym-model", version: 1}
        let mut model = vec![0x82, 0xa6];
        model.extend(b"format");
        model.push(0xad);
        model.extend(b"parasym-model");
        model.push(0xa7);
        model.extend(b"version");
        model.push(0x01);
        assert_eq!(
            msg(&model),
            "not a parasym dataset file: its format is `parasym-model`, not `parasym-dataset`"
        );
        assert_eq!(check_head(&model, "parasym-model", 1), Ok(()));
        assert_eq!(
            check_head(&model, "parasym-model", 2).unwrap_err(),
            "model format version 1 (this build reads version 2)"
        );
        assert_eq!(
            msg(&model[..5]),
            "not a parasym dataset file: the file ends inside its header"
        );
    }
}
