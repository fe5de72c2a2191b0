//! Checks a parsed domain and problem before grounding: every name is declared once, and every
//! atom names a declared predicate with its arity, declared objects, constants and variables,
//! and arguments of the declared types.
//!
//! [`select`](crate::select) runs [`check`] on the pair it picks, so [`load`](crate::load) and
//! `parasym solve` refuse a file that would otherwise ground to a wrong task. Each error names
//! the file at fault (the domain's or the problem's), its line and column.

use std::collections::HashMap;

use crate::ast::{AtomicFormula, Domain, Eff, Gd, ProblemDef, Term, Typed};
use crate::error::TypeMismatch;
use crate::sexp::Pos;
use crate::{Error, Result};

/// Checks `problem` against `domain`.
///
/// - Types: declared once, parents declared (`object` is the root), no cycles.
/// - Constants, objects: declared once across the domain's `:constants` and the problem's
///   `:objects`, of declared types. Actions may name either.
/// - Predicates, actions, action parameters, quantified variables of one quantifier: declared
///   once; parameter types declared.
/// - Atoms of preconditions, effects, `:init` and `:goal`: a declared predicate with as many
///   arguments as it declares; each argument a variable in scope or a constant/object. A
///   constant or object must be of the declared type of its place or a subtype of it; a
///   variable of such a type or of a supertype (the bindings outside the place's type make the
///   atom false), never of an unrelated type. `:init` holds ground atoms only.
/// - Numeric effects: only on `reward`.
///
/// # Errors
/// [`Error::Duplicate`], [`Error::Unknown`], [`Error::Arity`], [`Error::Type`],
/// [`Error::Unsupported`], each with the file, line and column of the fault.
pub fn check(domain: &Domain, problem: &ProblemDef) -> Result<()> {
    let mut c = Checker {
        domain,
        parents: HashMap::with_capacity(domain.types.len()),
        objects: HashMap::with_capacity(domain.constants.len() + problem.objects.len()),
        predicates: HashMap::with_capacity(domain.predicates.len()),
        file: &domain.file,
    };
    c.types()?;
    for o in &domain.constants {
        c.object(o, "constant")?;
    }
    c.predicates()?;
    // Actions may name the problem's objects as well as the domain's constants (as the
    // grounder allows, and files that hold both a domain and its problem do).
    c.file = &problem.file;
    for o in &problem.objects {
        c.object(o, "object")?;
    }
    c.file = &domain.file;
    let mut actions: HashMap<&str, ()> = HashMap::new();
    for a in &domain.actions {
        if actions.insert(&a.name, ()).is_some() {
            return Err(c.duplicate("action", &a.name, a.pos));
        }
        let mut env = Vec::new();
        c.bind(&a.parameters, &mut env, "parameter")?;
        c.gd(&a.precondition, &mut env)?;
        c.eff(&a.effect, &mut env)?;
    }
    c.file = &problem.file;
    for a in &problem.init {
        c.atom(a, &[])?;
    }
    c.gd(&problem.goal, &mut Vec::new())
}

struct Checker<'a> {
    domain: &'a Domain,
    /// Each declared type and its parent.
    parents: HashMap<&'a str, &'a str>,
    /// Each constant and object and its type.
    objects: HashMap<&'a str, &'a str>,
    /// Each predicate's parameters (and their types).
    predicates: HashMap<&'a str, &'a [Typed]>,
    /// The file being checked.
    file: &'a str,
}

/// Variables in scope, innermost last, with their types.
type Env<'a> = Vec<(&'a str, &'a str)>;

impl<'a> Checker<'a> {
    fn duplicate(&self, what: &'static str, name: &str, pos: Pos) -> Error {
        Error::Duplicate {
            file: self.file.into(),
            line: pos.line,
            column: pos.column,
            what,
            name: name.into(),
        }
    }

    fn unknown(&self, what: &'static str, name: &str, pos: Pos) -> Error {
        Error::Unknown {
            file: self.file.into(),
            line: pos.line,
            column: pos.column,
            what,
            name: name.into(),
        }
    }

    fn types(&mut self) -> Result<()> {
        for t in &self.domain.types {
            if t.name == "object" {
                continue;
            }
            if self.parents.insert(&t.name, &t.ty).is_some() {
                return Err(self.duplicate("type", &t.name, t.pos));
            }
        }
        for t in &self.domain.types {
            self.known_type(&t.ty, t.pos)?;
            // A parent chain longer than the number of types has a cycle.
            let mut ty: &str = &t.name;
            for _ in 0..=self.parents.len() {
                match self.parents.get(ty) {
                    Some(p) => ty = p,
                    None => break,
                }
            }
            if self.parents.contains_key(ty) {
                return Err(Error::Syntax {
                    file: self.file.into(),
                    line: t.pos.line,
                    column: t.pos.column,
                    message: format!("type `{}` is its own ancestor", t.name),
                });
            }
        }
        Ok(())
    }

    fn known_type(&self, ty: &str, pos: Pos) -> Result<()> {
        if ty == "object" || self.parents.contains_key(ty) {
            Ok(())
        } else {
            Err(self.unknown("type", ty, pos))
        }
    }

    /// Whether `ty` is `of` or one of its subtypes (the type graph is acyclic).
    fn is_subtype(&self, ty: &str, of: &str) -> bool {
        if of == "object" {
            return true;
        }
        let mut ty = ty;
        loop {
            if ty == of {
                return true;
            }
            match self.parents.get(ty) {
                Some(p) => ty = p,
                None => return false,
            }
        }
    }

    fn object(&mut self, o: &'a Typed, what: &'static str) -> Result<()> {
        self.known_type(&o.ty, o.pos)?;
        if self.objects.insert(&o.name, &o.ty).is_some() {
            return Err(self.duplicate(what, &o.name, o.pos));
        }
        Ok(())
    }

    fn predicates(&mut self) -> Result<()> {
        for p in &self.domain.predicates {
            let mut env = Vec::new();
            self.bind(&p.parameters, &mut env, "parameter")?;
            if self.predicates.insert(&p.name, &p.parameters).is_some() {
                return Err(self.duplicate("predicate", &p.name, p.pos));
            }
        }
        Ok(())
    }

    /// Puts `vars` in scope: each declared once in the list, of a declared type.
    fn bind(&self, vars: &'a [Typed], env: &mut Env<'a>, what: &'static str) -> Result<()> {
        for (i, v) in vars.iter().enumerate() {
            self.known_type(&v.ty, v.pos)?;
            if vars[..i].iter().any(|w| w.name == v.name) {
                return Err(self.duplicate(what, &v.name, v.pos));
            }
        }
        env.extend(vars.iter().map(|v| (v.name.as_str(), v.ty.as_str())));
        Ok(())
    }

    /// The type of a term: a variable in scope, or a constant or object.
    fn term_type(&self, t: &Term, env: &[(&'a str, &'a str)], pos: Pos) -> Result<&'a str> {
        match t {
            Term::Var(v) => env
                .iter()
                .rev()
                .find(|(n, _)| n == v)
                .map(|(_, ty)| *ty)
                .ok_or_else(|| self.unknown("variable", v, pos)),
            Term::Name(n) => self
                .objects
                .get(n.as_str())
                .copied()
                .ok_or_else(|| self.unknown("object", n, pos)),
        }
    }

    fn atom(&self, a: &AtomicFormula, env: &[(&'a str, &'a str)]) -> Result<()> {
        let Some(&params) = self.predicates.get(a.predicate.as_str()) else {
            return Err(self.unknown("predicate", &a.predicate, a.pos));
        };
        if params.len() != a.args.len() {
            return Err(Error::Arity {
                file: self.file.into(),
                line: a.pos.line,
                column: a.pos.column,
                predicate: a.predicate.to_string(),
                expected: params.len(),
                found: a.args.len(),
            });
        }
        for (i, (t, param)) in a.args.iter().zip(params).enumerate() {
            let expected = param.ty.as_str();
            let found = self.term_type(t, env, a.pos)?;
            // A variable may be of a supertype of its place: the bindings outside the place's
            // type make the atom false (mdpsim narrows the variable the same way). A constant
            // or object must be of the place's type.
            let fits = self.is_subtype(found, expected)
                || (matches!(t, Term::Var(_)) && self.is_subtype(expected, found));
            if !fits {
                return Err(Error::Type(Box::new(TypeMismatch {
                    file: self.file.into(),
                    line: a.pos.line,
                    column: a.pos.column,
                    predicate: a.predicate.to_string(),
                    index: i + 1,
                    argument: t.text().into(),
                    found: found.into(),
                    expected: expected.into(),
                })));
            }
        }
        Ok(())
    }

    fn gd(&self, g: &'a Gd, env: &mut Env<'a>) -> Result<()> {
        match g {
            Gd::And(gs) | Gd::Or(gs) => gs.iter().try_for_each(|g| self.gd(g, env)),
            Gd::Not(g) => self.gd(g, env),
            Gd::Imply(a, b) => {
                self.gd(a, env)?;
                self.gd(b, env)
            }
            Gd::Exists(vars, body) | Gd::Forall(vars, body) => {
                let depth = env.len();
                self.bind(vars, env, "variable")?;
                let r = self.gd(body, env);
                env.truncate(depth);
                r
            }
            Gd::Equal(a, b, pos) => {
                self.term_type(a, env, *pos)?;
                self.term_type(b, env, *pos)?;
                Ok(())
            }
            Gd::Atom(a) => self.atom(a, env),
        }
    }

    fn eff(&self, e: &'a Eff, env: &mut Env<'a>) -> Result<()> {
        match e {
            Eff::And(es) => es.iter().try_for_each(|e| self.eff(e, env)),
            Eff::Add(a) | Eff::Del(a) => self.atom(a, env),
            Eff::Forall(vars, body) => {
                let depth = env.len();
                self.bind(vars, env, "variable")?;
                let r = self.eff(body, env);
                env.truncate(depth);
                r
            }
            Eff::When(c, body) => {
                self.gd(c, env)?;
                self.eff(body, env)
            }
            Eff::Probabilistic(bs) => bs.iter().try_for_each(|(_, e)| self.eff(e, env)),
            Eff::Increase(f, _, pos) if f != "reward" => Err(Error::Unsupported {
                file: self.file.into(),
                line: pos.line,
                column: pos.column,
                message: format!("numeric fluent `{f}` (only `reward` is supported)"),
            }),
            Eff::Increase(..) => Ok(()),
        }
    }
}
