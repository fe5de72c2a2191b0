//! The s-expression layer of PPDDL: tokens with positions, nested lists.

use crate::{Error, Result};

/// A position in a file: 1-based line and column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Pos {
    /// 1-based line.
    pub line: u32,
    /// 1-based column.
    pub column: u32,
}

/// An s-expression: a symbol (lower-cased) or a list, with where it starts.
#[derive(Clone, Debug, PartialEq)]
pub enum Sexp {
    /// A name, keyword, variable or number.
    Symbol(String, Pos),
    /// A parenthesized list.
    List(Vec<Sexp>, Pos),
}

impl Sexp {
    /// Where the expression starts.
    pub fn pos(&self) -> Pos {
        match self {
            Sexp::Symbol(_, p) | Sexp::List(_, p) => *p,
        }
    }
}

/// The deepest nesting of lists [`read_all`] accepts. The parser, the grounder and the writers
/// recurse on the nesting, so the limit bounds their stack use; PPDDL written by hand or by the
/// IPPC generators nests well under 50 levels.
pub const MAX_DEPTH: usize = 1000;

/// Reads every top-level s-expression of `text`. PDDL names are case-insensitive, so symbols
/// are lower-cased; `;` starts a comment; a `-` that begins a token and is followed by a letter
/// is a separate token (`?x -zone` is `?x - zone`).
///
/// # Errors
/// [`Error::Syntax`] for unbalanced parentheses or a symbol at top level, [`Error::TooDeep`]
/// at the `(` that nests lists deeper than [`MAX_DEPTH`].
pub fn read_all(text: &str, file: &str) -> Result<Vec<Sexp>> {
    let mut stack: Vec<(Vec<Sexp>, Pos)> = Vec::new();
    let mut top = Vec::new();
    let mut chars = text.chars().peekable();
    let (mut line, mut column) = (1u32, 1u32);
    while let Some(&c) = chars.peek() {
        let here = Pos { line, column };
        let bump = |ch: char, line: &mut u32, column: &mut u32| {
            if ch == '\n' {
                *line += 1;
                *column = 1;
            } else {
                *column += 1;
            }
        };
        if c == ';' {
            while let Some(&d) = chars.peek() {
                if d == '\n' {
                    break;
                }
                chars.next();
                bump(d, &mut line, &mut column);
            }
        } else if c.is_whitespace() {
            chars.next();
            bump(c, &mut line, &mut column);
        } else if c == '(' {
            if stack.len() >= MAX_DEPTH {
                return Err(Error::TooDeep {
                    file: file.into(),
                    line: here.line,
                    column: here.column,
                    limit: MAX_DEPTH,
                });
            }
            chars.next();
            bump(c, &mut line, &mut column);
            stack.push((Vec::new(), here));
        } else if c == ')' {
            chars.next();
            bump(c, &mut line, &mut column);
            let (items, start) = stack.pop().ok_or_else(|| Error::Syntax {
                file: file.into(),
                line: here.line,
                column: here.column,
                message: "unbalanced `)`".into(),
            })?;
            let list = Sexp::List(items, start);
            match stack.last_mut() {
                Some((parent, _)) => parent.push(list),
                None => top.push(list),
            }
        } else {
            let mut tok = String::new();
            while let Some(&d) = chars.peek() {
                if d.is_whitespace() || d == '(' || d == ')' || d == ';' {
                    break;
                }
                // `-zone` right after the start of a token: the type marker then the type.
                if tok == "-" && d.is_alphabetic() {
                    break;
                }
                tok.extend(d.to_lowercase());
                chars.next();
                bump(d, &mut line, &mut column);
            }
            let sym = Sexp::Symbol(tok, here);
            match stack.last_mut() {
                Some((parent, _)) => parent.push(sym),
                None => {
                    return Err(Error::Syntax {
                        file: file.into(),
                        line: here.line,
                        column: here.column,
                        message: "expected `(` at top level".into(),
                    });
                }
            }
        }
    }
    if let Some((_, start)) = stack.last() {
        return Err(Error::Syntax {
            file: file.into(),
            line: start.line,
            column: start.column,
            message: "this `(` is never closed".into(),
        });
    }
    Ok(top)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

    #[test]
    fn positions_case_and_type_markers() {
        let v = read_all("; c\n(Define (X ?a -zone))", "f").unwrap();
        let Sexp::List(items, p) = &v[0] else {
            panic!("list expected")
        };
        assert_eq!(*p, Pos { line: 2, column: 1 });
        assert_eq!(
            items[0],
            Sexp::Symbol("define".into(), Pos { line: 2, column: 2 })
        );
        let Sexp::List(inner, _) = &items[1] else {
            panic!("list expected")
        };
        let names: Vec<_> = inner
            .iter()
            .map(|s| match s {
                Sexp::Symbol(n, _) => n.clone(),
                Sexp::List(..) => String::new(),
            })
            .collect();
        assert_eq!(names, ["x", "?a", "-", "zone"]);
    }

    #[test]
    fn unbalanced_parentheses_are_located() {
        match read_all("(a\n  (b)", "f.pddl") {
            Err(Error::Syntax { line, column, .. }) => assert_eq!((line, column), (1, 1)),
            other => panic!("{other:?}"),
        }
        match read_all("(a))", "f.pddl") {
            Err(Error::Syntax { line, column, .. }) => assert_eq!((line, column), (1, 4)),
            other => panic!("{other:?}"),
        }
    }
}
