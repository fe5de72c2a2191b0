//! PPDDL domains and problems as written (before grounding).

use crate::sexp::Pos;

/// A term: a variable (`?x`, kept with its `?`) or an object/constant name.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Term {
    /// `?x`.
    Var(String),
    /// An object or constant.
    Name(String),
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
    pub name: String,
    /// Its type.
    pub ty: String,
    /// Where the name was written.
    pub pos: Pos,
}

/// An atomic formula `(pred t1 ... tn)`.
#[derive(Clone, Debug, PartialEq)]
pub struct AtomicFormula {
    /// The predicate.
    pub predicate: String,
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
    Increase(String, f64, Pos),
}

/// An action schema.
#[derive(Clone, Debug, PartialEq)]
pub struct ActionSchema {
    /// Its name.
    pub name: String,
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
    pub name: String,
    /// Its typed parameters.
    pub parameters: Vec<Typed>,
    /// Where it was written.
    pub pos: Pos,
}

/// A PPDDL domain.
#[derive(Clone, Debug, PartialEq)]
pub struct Domain {
    /// Its name.
    pub name: String,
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
    pub name: String,
    /// The file it was read from (the name given to [`parse_str`](crate::parse_str)).
    pub file: String,
    /// Where its `(define` starts.
    pub pos: Pos,
    /// The `:domain` it is for.
    pub domain: String,
    /// Where the domain's name is written.
    pub domain_pos: Pos,
    /// `:objects`.
    pub objects: Vec<Typed>,
    /// Atoms of `:init`.
    pub init: Vec<AtomicFormula>,
    /// Numeric facts of `:init`, `(= (f) v)`.
    pub init_numeric: Vec<(String, f64)>,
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
