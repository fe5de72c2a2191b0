//! The one error type of `ppddl`.

/// Everything that can go wrong reading, grounding or writing PPDDL. Each variant names the
/// input at fault; positions are 1-based lines and columns.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The text is not well-formed PPDDL.
    #[error("{file}:{line}:{column}: {message}")]
    Syntax {
        /// The file (or the name given to a string being parsed).
        file: String,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        column: u32,
        /// What is wrong.
        message: String,
    },
    /// A name is used that was never declared (predicate, type, object, variable, domain).
    #[error("{file}:{line}:{column}: unknown {what} `{name}`")]
    Unknown {
        /// The file.
        file: String,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        column: u32,
        /// The kind of name: `predicate`, `type`, `object`, `variable`, ...
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A construct the crate does not support (e.g. numeric fluents other than `reward`).
    #[error("{file}:{line}:{column}: unsupported: {message}")]
    Unsupported {
        /// The file.
        file: String,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        column: u32,
        /// What is not supported.
        message: String,
    },
    /// The input nests lists deeper than [`MAX_DEPTH`](crate::sexp::MAX_DEPTH).
    #[error("{file}:{line}:{column}: lists nested deeper than {limit} levels")]
    TooDeep {
        /// The file.
        file: String,
        /// 1-based line of the `(` that opens one level too many.
        line: u32,
        /// 1-based column.
        column: u32,
        /// The deepest nesting accepted.
        limit: usize,
    },
    /// A number that is not finite (`inf`, `nan`, `1e400`, `1/0`), or not a number at all.
    #[error("{file}:{line}:{column}: expected a finite number, found `{text}`")]
    BadNumber {
        /// The file.
        file: String,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        column: u32,
        /// The text found.
        text: String,
    },
    /// A requirement flag that PPDDL 1.0 does not define, or that this crate does not support.
    #[error("{file}:{line}:{column}: unknown or unsupported requirement `{name}`")]
    Requirement {
        /// The file.
        file: String,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        column: u32,
        /// The flag, with its colon.
        name: String,
    },
    /// A name declared twice (object, constant, type, predicate, action, parameter, section).
    #[error("{file}:{line}:{column}: {what} `{name}` is declared twice")]
    Duplicate {
        /// The file of the second declaration.
        file: String,
        /// 1-based line of the second declaration.
        line: u32,
        /// 1-based column.
        column: u32,
        /// The kind of name: `object`, `type`, `predicate`, ...
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A predicate used with the wrong number of arguments.
    #[error(
        "{file}:{line}:{column}: predicate `{predicate}` has {expected} parameters, but {found} arguments are given"
    )]
    Arity {
        /// The file.
        file: String,
        /// 1-based line of the atom.
        line: u32,
        /// 1-based column.
        column: u32,
        /// The predicate.
        predicate: String,
        /// Its declared arity.
        expected: usize,
        /// The number of arguments given.
        found: usize,
    },
    /// An argument whose type is not the declared type of its place (nor a subtype of it).
    #[error("{0}")]
    Type(Box<TypeMismatch>),
    /// A problem without a `(:goal ...)` section.
    #[error("{file}:{line}:{column}: problem `{problem}` has no `(:goal ...)`")]
    NoGoal {
        /// The problem's file.
        file: String,
        /// 1-based line of the problem's `(define`.
        line: u32,
        /// 1-based column.
        column: u32,
        /// The problem's name.
        problem: String,
    },
    /// A problem names a domain that none of the files given defines.
    #[error(
        "{file}:{line}:{column}: problem `{problem}` is for domain `{wanted}`, but the files given define {given}"
    )]
    WrongDomain {
        /// The problem's file.
        file: String,
        /// 1-based line of its `(:domain ...)`.
        line: u32,
        /// 1-based column.
        column: u32,
        /// The problem's name.
        problem: String,
        /// The domain it names.
        wanted: String,
        /// The domains given, as text (`` `a`, `b` `` or `no domain`).
        given: String,
    },
    /// A file could not be read.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The files given do not hold what is needed (no problem, no matching domain, ...).
    #[error("{0}")]
    Missing(String),
    /// Grounding produced too large a task (a precondition's disjunctive normal form).
    #[error("action `{action}`: {message}")]
    TooLarge {
        /// The grounded action.
        action: String,
        /// What grew too large.
        message: String,
    },
    /// A symbolic model cannot be written (bad probability, unknown symbol, ...).
    #[error("symbolic model `{model}`: {message}")]
    Model {
        /// The model's name.
        model: String,
        /// What is wrong.
        message: String,
    },
}

/// The details of [`Error::Type`]: an argument of the wrong type.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "{file}:{line}:{column}: argument {index} of `{predicate}` is `{argument}` of type `{found}`, where `{expected}` is expected"
)]
pub struct TypeMismatch {
    /// The file.
    pub file: String,
    /// 1-based line of the atom.
    pub line: u32,
    /// 1-based column.
    pub column: u32,
    /// The predicate.
    pub predicate: String,
    /// 1-based index of the argument.
    pub index: usize,
    /// The argument as written.
    pub argument: String,
    /// Its type.
    pub found: String,
    /// The type the predicate declares there.
    pub expected: String,
}

/// `Result` with [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
