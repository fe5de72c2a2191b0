//! The s-expression layer of PPDDL: tokens with positions, nested lists.
//!
//! [`Reader`] reads tokens one at a time, borrowing them from the text (a token is copied only
//! when it has upper-case letters to lower-case), so that the parser can build the
//! definitions without holding a tree of the whole file: it reads one section, action or fact
//! at a time with [`Reader::read`]. [`validate`] checks the nesting of a whole text first, in
//! memory bounded by [`MAX_DEPTH`], so that a malformed file is refused before anything in it
//! is parsed, as when the whole tree was read first. [`read_all`] reads the whole tree.

use std::borrow::Cow;

use crate::{Error, Result};

/// A position in a file: 1-based line and column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Pos {
    /// 1-based line.
    pub line: u32,
    /// 1-based column.
    pub column: u32,
}

/// An s-expression: a symbol (lower-cased) or a list, with where it starts. Symbols borrow
/// from the text read unless lower-casing changed them.
#[derive(Clone, Debug, PartialEq)]
pub enum Sexp<'a> {
    /// A name, keyword, variable or number.
    Symbol(Cow<'a, str>, Pos),
    /// A parenthesized list.
    List(Vec<Sexp<'a>>, Pos),
}

impl Sexp<'_> {
    /// Where the expression starts.
    pub fn pos(&self) -> Pos {
        match self {
            Sexp::Symbol(_, p) | Sexp::List(_, p) => *p,
        }
    }
}

/// The deepest nesting of lists [`validate`] (so the parser and [`read_all`]) accepts. The parser, the grounder and the writers
/// recurse on the nesting, so the limit bounds their stack use; PPDDL written by hand or by the
/// IPPC generators nests well under 50 levels.
pub const MAX_DEPTH: usize = 1000;

/// One token of PPDDL text.
#[derive(Clone, Debug, PartialEq)]
pub enum Token<'a> {
    /// `(`.
    Open(Pos),
    /// `)`.
    Close(Pos),
    /// A name, keyword, variable or number, lower-cased.
    Symbol(Cow<'a, str>, Pos),
}

/// The tokens of a text, in order. PDDL names are case-insensitive, so symbols are
/// lower-cased; `;` starts a comment; a `-` that begins a token and is followed by a letter
/// is a separate token (`?x -zone` is `?x - zone`).
///
/// The reader does not check the nesting: [`validate`] does, and [`Reader::read`] assumes it.
#[derive(Clone, Debug)]
pub struct Reader<'a> {
    text: &'a str,
    /// Byte offset of the next character.
    at: usize,
    line: u32,
    column: u32,
    peeked: Option<Token<'a>>,
}

impl<'a> Reader<'a> {
    /// A reader at the start of `text`.
    pub fn new(text: &'a str) -> Self {
        Reader {
            text,
            at: 0,
            line: 1,
            column: 1,
            peeked: None,
        }
    }

    /// Where the next character is.
    fn here(&self) -> Pos {
        Pos {
            line: self.line,
            column: self.column,
        }
    }

    fn bump(&mut self, c: char) {
        self.at += c.len_utf8();
        if c == '\n' {
            self.line += 1;
            self.column = 1;
        } else {
            self.column += 1;
        }
    }

    /// The next token without consuming it.
    pub fn peek(&mut self) -> Option<&Token<'a>> {
        if self.peeked.is_none() {
            self.peeked = self.scan();
        }
        self.peeked.as_ref()
    }

    /// Reads the next token (`None` at the end of the text).
    #[allow(clippy::should_implement_trait)] // also `peek` and `read`: not a plain iterator
    pub fn next(&mut self) -> Option<Token<'a>> {
        match self.peeked.take() {
            Some(t) => Some(t),
            None => self.scan(),
        }
    }

    fn scan(&mut self) -> Option<Token<'a>> {
        loop {
            let c = self.text[self.at..].chars().next()?;
            let here = self.here();
            match c {
                ';' => {
                    while let Some(d) = self.text[self.at..].chars().next() {
                        if d == '\n' {
                            break;
                        }
                        self.bump(d);
                    }
                }
                '(' => {
                    self.bump(c);
                    return Some(Token::Open(here));
                }
                ')' => {
                    self.bump(c);
                    return Some(Token::Close(here));
                }
                c if c.is_whitespace() => self.bump(c),
                _ => return Some(Token::Symbol(self.symbol(), here)),
            }
        }
    }

    /// The symbol that starts at the next character (which is not a delimiter).
    fn symbol(&mut self) -> Cow<'a, str> {
        let start = self.at;
        let text = self.text;
        for d in text[start..].chars() {
            if d.is_whitespace() || d == '(' || d == ')' || d == ';' {
                break;
            }
            // `-zone` right after the start of a token: the type marker then the type.
            if self.at == start + 1 && text.as_bytes()[start] == b'-' && d.is_alphabetic() {
                break;
            }
            self.bump(d);
        }
        lower(&text[start..self.at])
    }

    /// Reads the next s-expression: a symbol, or a list up to its `)`; `None` at a `)` (which
    /// is consumed) or at the end of the text. The nesting must have passed [`validate`]:
    /// a list left open by the end of the text ends there.
    pub fn read(&mut self) -> Option<Sexp<'a>> {
        match self.next()? {
            Token::Close(_) => None,
            Token::Symbol(s, p) => Some(Sexp::Symbol(s, p)),
            Token::Open(p) => Some(self.read_list(p)),
        }
    }

    /// Reads the items of a list whose `(`, at `start`, has just been read, up to and with its
    /// `)`. As [`read`](Self::read), for text that passed [`validate`].
    pub fn read_list(&mut self, start: Pos) -> Sexp<'a> {
        // An explicit stack, not recursion: the reader's own stack use does not depend on the
        // nesting.
        let mut open: Vec<Pos> = vec![start];
        let mut stack: Vec<Vec<Sexp<'a>>> = vec![Vec::new()];
        loop {
            let item = match self.next() {
                Some(Token::Open(p)) => {
                    open.push(p);
                    stack.push(Vec::new());
                    continue;
                }
                Some(Token::Symbol(s, p)) => Sexp::Symbol(s, p),
                Some(Token::Close(_)) | None => {
                    let (Some(items), Some(p)) = (stack.pop(), open.pop()) else {
                        return Sexp::List(Vec::new(), start);
                    };
                    let list = Sexp::List(items, p);
                    if stack.is_empty() {
                        return list;
                    }
                    list
                }
            };
            if let Some(parent) = stack.last_mut() {
                parent.push(item);
            }
        }
    }
}

/// `token` lower-cased character by character (as `char::to_lowercase`), borrowed when that
/// changes nothing.
fn lower(token: &str) -> Cow<'_, str> {
    if token.is_ascii() {
        if token.bytes().any(|b| b.is_ascii_uppercase()) {
            Cow::Owned(token.to_ascii_lowercase())
        } else {
            Cow::Borrowed(token)
        }
    } else if token.chars().all(|c| {
        let mut l = c.to_lowercase();
        l.next() == Some(c) && l.next().is_none()
    }) {
        Cow::Borrowed(token)
    } else {
        Cow::Owned(token.chars().flat_map(char::to_lowercase).collect())
    }
}

/// Checks the nesting of `text`: parentheses balanced, no symbol outside a list, lists nested
/// at most [`MAX_DEPTH`] deep. It holds only the positions of the lists open, so a text of any
/// size is checked in memory bounded by [`MAX_DEPTH`].
///
/// # Errors
/// [`Error::Syntax`] for unbalanced parentheses or a symbol at top level, [`Error::TooDeep`]
/// at the `(` that nests lists deeper than [`MAX_DEPTH`].
pub fn validate(text: &str, file: &str) -> Result<()> {
    let syntax = |p: Pos, message: &str| Error::Syntax {
        file: file.into(),
        line: p.line,
        column: p.column,
        message: message.into(),
    };
    let mut open: Vec<Pos> = Vec::new();
    let mut reader = Reader::new(text);
    while let Some(t) = reader.next() {
        match t {
            Token::Open(p) => {
                if open.len() >= MAX_DEPTH {
                    return Err(Error::TooDeep {
                        file: file.into(),
                        line: p.line,
                        column: p.column,
                        limit: MAX_DEPTH,
                    });
                }
                open.push(p);
            }
            Token::Close(p) => {
                if open.pop().is_none() {
                    return Err(syntax(p, "unbalanced `)`"));
                }
            }
            Token::Symbol(_, p) => {
                if open.is_empty() {
                    return Err(syntax(p, "expected `(` at top level"));
                }
            }
        }
    }
    match open.last() {
        Some(p) => Err(syntax(*p, "this `(` is never closed")),
        None => Ok(()),
    }
}

/// Reads every top-level s-expression of `text`, as [`Reader`] tokenizes it, after
/// [`validate`]. The parser does not use it: it reads one section at a time.
///
/// # Errors
/// As [`validate`].
pub fn read_all<'a>(text: &'a str, file: &str) -> Result<Vec<Sexp<'a>>> {
    validate(text, file)?;
    let mut reader = Reader::new(text);
    Ok(std::iter::from_fn(|| reader.read()).collect())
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
                Sexp::Symbol(n, _) => n.to_string(),
                Sexp::List(..) => String::new(),
            })
            .collect();
        assert_eq!(names, ["x", "?a", "-", "zone"]);
    }

    #[test]
    fn unchanged_symbols_are_borrowed() {
        let v = read_all("(ab Cd -e ÉTÉ été)", "f").unwrap();
        let Sexp::List(items, _) = &v[0] else {
            panic!("list expected")
        };
        let kinds: Vec<_> = items
            .iter()
            .map(|s| match s {
                Sexp::Symbol(Cow::Borrowed(t), _) => format!("borrowed {t}"),
                Sexp::Symbol(Cow::Owned(t), _) => format!("owned {t}"),
                Sexp::List(..) => String::new(),
            })
            .collect();
        assert_eq!(
            kinds,
            [
                "borrowed ab",
                "owned cd",
                "borrowed -",
                "borrowed e",
                "owned été",
                "borrowed été"
            ]
        );
        // Columns count characters, not bytes.
        assert_eq!(
            items[5].pos(),
            Pos {
                line: 1,
                column: 15
            }
        );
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
        match read_all("(a)\n  b", "f.pddl") {
            Err(Error::Syntax {
                line, column, file, ..
            }) => assert_eq!((line, column, file.as_str()), (2, 3, "f.pddl")),
            other => panic!("{other:?}"),
        }
        // The innermost list left open is the one named.
        match read_all("(a\n (b\n  (c)", "f.pddl") {
            Err(Error::Syntax { line, column, .. }) => assert_eq!((line, column), (2, 2)),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn reading_one_expression_at_a_time() {
        let text = "(a (b c) d) (e)";
        let mut r = Reader::new(text);
        assert_eq!(r.next(), Some(Token::Open(Pos { line: 1, column: 1 })));
        assert!(matches!(r.read(), Some(Sexp::Symbol(s, _)) if s == "a"));
        assert!(matches!(r.read(), Some(Sexp::List(v, _)) if v.len() == 2));
        assert!(matches!(r.peek(), Some(Token::Symbol(s, _)) if s == "d"));
        assert!(matches!(r.read(), Some(Sexp::Symbol(s, _)) if s == "d"));
        assert_eq!(r.read(), None);
        assert_eq!(read_all(text, "f").unwrap()[1], r.read().unwrap());
        assert_eq!(r.read(), None);
    }
}
