//! PPDDL domains and problems as written (before grounding).

use std::borrow::Borrow;
use std::fmt;
use std::ops::Deref;
use std::sync::Arc;

use crate::sexp::Pos;

/// A name as written (lower-cased): a predicate, type, object, variable, action, domain or
/// problem. The parser interns names: every occurrence of a name in one file shares one
/// allocation, so a definition costs a pointer per name written, not a string.
///
/// It dereferences to `str`, compares with `str` and prints (`Display` and `Debug`) as the
/// text it holds.
#[derive(Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Name(Arc<str>);

impl Name {
    /// The name as text.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl Deref for Name {
    type Target = str;
    fn deref(&self) -> &str {
        &self.0
    }
}

impl AsRef<str> for Name {
    fn as_ref(&self) -> &str {
        &self.0
    }
}

impl Borrow<str> for Name {
    fn borrow(&self) -> &str {
        &self.0
    }
}

impl From<&str> for Name {
    fn from(s: &str) -> Self {
        Name(s.into())
    }
}

impl From<String> for Name {
    fn from(s: String) -> Self {
        Name(s.into())
    }
}

impl From<Name> for String {
    fn from(n: Name) -> Self {
        n.0.as_ref().to_owned()
    }
}

impl fmt::Display for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&*self.0, f)
    }
}

impl fmt::Debug for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(&*self.0, f)
    }
}

impl PartialEq<str> for Name {
    fn eq(&self, other: &str) -> bool {
        &*self.0 == other
    }
}

impl PartialEq<&str> for Name {
    fn eq(&self, other: &&str) -> bool {
        &*self.0 == *other
    }
}

impl PartialEq<String> for Name {
    fn eq(&self, other: &String) -> bool {
        *self.0 == **other
    }
}

impl PartialEq<Name> for str {
    fn eq(&self, other: &Name) -> bool {
        self == &*other.0
    }
}

impl PartialEq<Name> for &str {
    fn eq(&self, other: &Name) -> bool {
        *self == &*other.0
    }
}

/// A term: a variable (`?x`, kept with its `?`) or an object/constant name.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Term {
    /// `?x`.
    Var(Name),
    /// An object or constant.
    Name(Name),
}

impl Term {
    /// The term as PPDDL text.
    pub fn text(&self) -> &str {
        match self {
            Term::Var(s) | Term::Name(s) => s,
        }
    }
}

/// A typed name: `?x - zone` or `base - zone`; the type is `object` when none is given.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Typed {
    /// The variable (with `?`) or object name.
    pub name: Name,
    /// Its type.
    pub ty: Name,
    /// Where the name was written.
    pub pos: Pos,
}

/// An atomic formula `(pred t1 ... tn)`.
#[derive(Clone, Debug, PartialEq)]
pub struct AtomicFormula {
    /// The predicate.
    pub predicate: Name,
    /// The arguments.
    pub args: Vec<Term>,
    /// Where it was written.
    pub pos: Pos,
}

/// A goal description (precondition, `when` condition, goal).
#[derive(Clone, Debug, PartialEq)]
pub enum Gd {
    /// `(and ...)`; `(and)` is true.
    And(Vec<Gd>),
    /// `(or ...)`; `(or)` is false.
    Or(Vec<Gd>),
    /// `(not g)`.
    Not(Box<Gd>),
    /// `(imply a b)`.
    Imply(Box<Gd>, Box<Gd>),
    /// `(exists (vars) g)`.
    Exists(Vec<Typed>, Box<Gd>),
    /// `(forall (vars) g)`.
    Forall(Vec<Typed>, Box<Gd>),
    /// `(= a b)`.
    Equal(Term, Term, Pos),
    /// An atom.
    Atom(AtomicFormula),
}

/// An effect as written.
#[derive(Clone, Debug, PartialEq)]
pub enum Eff {
    /// `(and ...)`.
    And(Vec<Eff>),
    /// An atom made true.
    Add(AtomicFormula),
    /// `(not atom)`: an atom made false.
    Del(AtomicFormula),
    /// `(forall (vars) e)`.
    Forall(Vec<Typed>, Box<Eff>),
    /// `(when g e)`.
    When(Gd, Box<Eff>),
    /// `(probabilistic p1 e1 ... pn en)`.
    Probabilistic(Vec<(f64, Eff)>),
    /// `(increase (f) v)` (positive) or `(decrease (f) v)` (negative amount) of function `f`.
    Increase(Name, f64, Pos),
}

/// An action schema.
#[derive(Clone, Debug, PartialEq)]
pub struct ActionSchema {
    /// Its name.
    pub name: Name,
    /// `:parameters`.
    pub parameters: Vec<Typed>,
    /// `:precondition` (true when absent).
    pub precondition: Gd,
    /// `:effect`.
    pub effect: Eff,
    /// Where it was written.
    pub pos: Pos,
}

/// A predicate or function declaration.
#[derive(Clone, Debug, PartialEq)]
pub struct Declaration {
    /// Its name.
    pub name: Name,
    /// Its typed parameters.
    pub parameters: Vec<Typed>,
    /// Where it was written.
    pub pos: Pos,
}

/// A PPDDL domain.
#[derive(Clone, Debug, PartialEq)]
pub struct Domain {
    /// Its name.
    pub name: Name,
    /// The file it was read from (the name given to [`parse_str`](crate::parse_str)).
    pub file: String,
    /// Where its `(define` starts.
    pub pos: Pos,
    /// `:requirements`, as written (with the colon).
    pub requirements: Vec<String>,
    /// `:types`: each type with its parent (`object` when none).
    pub types: Vec<Typed>,
    /// `:constants`.
    pub constants: Vec<Typed>,
    /// `:predicates`.
    pub predicates: Vec<Declaration>,
    /// `:functions` (only `reward` is used by the grounder).
    pub functions: Vec<Declaration>,
    /// The action schemas.
    pub actions: Vec<ActionSchema>,
}

/// A `:metric` as written.
#[derive(Clone, Debug, PartialEq)]
pub struct MetricDef {
    /// `maximize` (true) or `minimize`.
    pub maximize: bool,
    /// The expression, as PPDDL text.
    pub expression: String,
}

/// A PPDDL problem.
#[derive(Clone, Debug, PartialEq)]
pub struct ProblemDef {
    /// Its name.
    pub name: Name,
    /// The file it was read from (the name given to [`parse_str`](crate::parse_str)).
    pub file: String,
    /// Where its `(define` starts.
    pub pos: Pos,
    /// The `:domain` it is for.
    pub domain: Name,
    /// Where the domain's name is written.
    pub domain_pos: Pos,
    /// `:objects`.
    pub objects: Vec<Typed>,
    /// Atoms of `:init`.
    pub init: Vec<AtomicFormula>,
    /// Numeric facts of `:init`, `(= (f) v)`.
    pub init_numeric: Vec<(Name, f64)>,
    /// `:goal` (a problem without one is refused).
    pub goal: Gd,
    /// `:goal-reward`.
    pub goal_reward: Option<f64>,
    /// `:metric`.
    pub metric: Option<MetricDef>,
}

/// One top-level `define` of a file.
#[derive(Clone, Debug, PartialEq)]
pub enum Definition {
    /// `(define (domain ...) ...)`.
    Domain(Domain),
    /// `(define (problem ...) ...)`.
    Problem(ProblemDef),
}
