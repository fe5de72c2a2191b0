//! PPDDL 1.0 text to [`Definition`]s, as the IPPC files use it.

use std::borrow::{Borrow, Cow};
use std::cell::RefCell;
use std::collections::HashSet;
use std::path::Path;

use crate::ast::{
    ActionSchema, AtomicFormula, Declaration, Definition, Domain, Eff, Gd, MetricDef, Name,
    ProblemDef, Term, Typed,
};
use crate::sexp::{Pos, Reader, Sexp, Token, validate};
use crate::{Error, Result};

/// Parses every `define` in `text`; `file` names the text in errors and is kept in each
/// definition ([`Domain::file`], [`ProblemDef::file`]) for the errors of [`select`].
///
/// # Errors
/// [`Error::Syntax`] with the line and column of the first malformed construct;
/// [`Error::TooDeep`] for lists nested deeper than [`MAX_DEPTH`](crate::sexp::MAX_DEPTH);
/// [`Error::BadNumber`] for a number that is not finite; [`Error::Requirement`] for a
/// requirement flag that is unknown or unsupported; [`Error::NoGoal`] for a problem without a
/// goal; [`Error::Unsupported`] for constructs this crate does not read.
///
/// The nesting of the whole text is checked first ([`validate`]), so a malformed file is
/// refused before anything in it is parsed. The text is then read one section, action or fact
/// at a time (the sections `:predicates`, `:constants`, `:types`, `:objects` and `:init` one
/// item at a time), so that no tree of the whole file is built, and names are interned
/// ([`Name`]): parsing holds the text, the definitions and one section.
pub fn parse_str(text: &str, file: &str) -> Result<Vec<Definition>> {
    validate(text, file)?;
    let p = Parser::new(file);
    let mut reader = Reader::new(text);
    let mut defs = Vec::new();
    while let Some(t) = reader.next() {
        match t {
            Token::Open(pos) => defs.push(p.definition_streamed(&mut reader, pos)?),
            // `validate` refused symbols and `)` at top level.
            Token::Symbol(_, pos) | Token::Close(pos) => {
                return p.err(pos, "expected `(` at top level");
            }
        }
    }
    Ok(defs)
}

/// As [`parse_str`], from the tree of the whole text: the way the text was read before the
/// parser read it one section at a time, kept to test that both give the same definitions.
#[cfg(test)]
pub(crate) fn parse_tree(text: &str, file: &str) -> Result<Vec<Definition>> {
    let p = Parser::new(file);
    crate::sexp::read_all(text, file)?
        .iter()
        .map(|s| p.definition(s))
        .collect()
}

/// Reads and parses a file.
///
/// # Errors
/// [`Error::Io`] when it cannot be read, else as [`parse_str`].
pub fn parse_file(path: &Path) -> Result<Vec<Definition>> {
    let file = path.display().to_string();
    let text = pamdp_core::io::read_text(path).map_err(|source| Error::Io {
        file: file.clone(),
        source,
    })?;
    parse_str(&text, &file)
}

/// Picks the problem (the first, or the one named `problem`) and the domain it names from a
/// list of definitions (e.g. one file holding both, or a domain file and a problem file), and
/// checks the pair with [`check`](crate::check::check): every name declared once and used
/// with its declared arity and types.
///
/// # Errors
/// [`Error::Missing`] when there is no such problem, [`Error::WrongDomain`] (naming the
/// problem's file) when no domain has the name the problem gives, else as
/// [`check`](crate::check::check).
pub fn select(defs: Vec<Definition>, problem: Option<&str>) -> Result<(Domain, ProblemDef)> {
    let mut domains = Vec::new();
    let mut problems = Vec::new();
    for d in defs {
        match d {
            Definition::Domain(d) => domains.push(d),
            Definition::Problem(p) => problems.push(p),
        }
    }
    let prob = match problem {
        Some(name) => problems.into_iter().find(|p| p.name == name),
        None => problems.into_iter().next(),
    }
    .ok_or_else(|| Error::Missing(format!("no problem {}", problem.unwrap_or("given"))))?;
    let Some(at) = domains.iter().position(|d| d.name == prob.domain) else {
        let given = if domains.is_empty() {
            "no domain".to_string()
        } else {
            domains
                .iter()
                .map(|d| format!("`{}` ({})", d.name, d.file))
                .collect::<Vec<_>>()
                .join(", ")
        };
        return Err(Error::WrongDomain {
            file: prob.file.clone(),
            line: prob.domain_pos.line,
            column: prob.domain_pos.column,
            problem: prob.name.to_string(),
            wanted: prob.domain.to_string(),
            given,
        });
    };
    let dom = domains.swap_remove(at);
    crate::check::check(&dom, &prob)?;
    Ok((dom, prob))
}

/// Loads a domain and problem from one file holding both, or a domain file and a problem file.
/// When only one file is given and it holds no domain, the file `domain.pddl` beside it is read
/// too (the IPPC layout).
///
/// # Errors
/// As [`parse_file`] and [`select`].
pub fn load(first: &Path, second: Option<&Path>) -> Result<(Domain, ProblemDef)> {
    let mut defs = parse_file(first)?;
    if let Some(s) = second {
        defs.extend(parse_file(s)?);
    } else if !defs.iter().any(|d| matches!(d, Definition::Domain(_))) {
        let sibling = first.with_file_name("domain.pddl");
        if sibling.exists() {
            defs.extend(parse_file(&sibling)?);
        }
    }
    select(defs, None)
}

/// The requirement flags accepted: those of PPDDL 1.0 whose constructs this crate reads.
/// Any other flag (a misspelling, or e.g. `:durative-actions`) is refused with
/// [`Error::Requirement`].
pub const SUPPORTED_REQUIREMENTS: &[&str] = &[
    ":strips",
    ":typing",
    ":equality",
    ":negative-preconditions",
    ":disjunctive-preconditions",
    ":existential-preconditions",
    ":universal-preconditions",
    ":quantified-preconditions",
    ":conditional-effects",
    ":adl",
    ":probabilistic-effects",
    ":rewards",
    ":mdp",
    ":fluents",
];

struct Parser<'a> {
    file: &'a str,
    /// Every name read so far, each once.
    names: RefCell<HashSet<Name>>,
}

type Items<'s, 'a> = &'s [Sexp<'a>];

/// The items of a section, read one at a time; `None` after its `)`.
struct Streamed<'r, 'a> {
    reader: &'r mut Reader<'a>,
}

impl<'a> Iterator for Streamed<'_, 'a> {
    type Item = Sexp<'a>;
    fn next(&mut self) -> Option<Sexp<'a>> {
        self.reader.read()
    }
}

impl<'f> Parser<'f> {
    fn new(file: &'f str) -> Self {
        Parser {
            file,
            names: RefCell::new(HashSet::new()),
        }
    }

    /// `text` interned.
    fn name(&self, text: &str) -> Name {
        let mut names = self.names.borrow_mut();
        if let Some(n) = names.get(text) {
            return n.clone();
        }
        let n = Name::from(text);
        names.insert(n.clone());
        n
    }

    fn err<T>(&self, pos: Pos, message: impl Into<String>) -> Result<T> {
        Err(Error::Syntax {
            file: self.file.into(),
            line: pos.line,
            column: pos.column,
            message: message.into(),
        })
    }

    fn list<'s, 'a>(&self, s: &'s Sexp<'a>, what: &str) -> Result<Items<'s, 'a>> {
        match s {
            Sexp::List(items, _) => Ok(items),
            Sexp::Symbol(t, p) => self.err(*p, format!("expected a list for {what}, found `{t}`")),
        }
    }

    fn symbol<'s>(&self, s: &'s Sexp<'_>, what: &str) -> Result<&'s str> {
        match s {
            Sexp::Symbol(t, _) => Ok(t),
            Sexp::List(_, p) => self.err(*p, format!("expected {what}, found a list")),
        }
    }

    fn head<'s, 'a>(&self, s: &'s Sexp<'a>, what: &str) -> Result<(&'s str, Items<'s, 'a>, Pos)> {
        let items = self.list(s, what)?;
        match items.first() {
            Some(h) => Ok((self.symbol(h, what)?, &items[1..], s.pos())),
            None => self.err(s.pos(), format!("empty list where {what} was expected")),
        }
    }

    fn requirement(&self, s: &Sexp<'_>) -> Result<String> {
        let r = self.symbol(s, "a requirement")?;
        if SUPPORTED_REQUIREMENTS.contains(&r) {
            Ok(r.to_string())
        } else {
            let p = s.pos();
            Err(Error::Requirement {
                file: self.file.into(),
                line: p.line,
                column: p.column,
                name: r.to_string(),
            })
        }
    }

    fn number(&self, s: &Sexp<'_>) -> Result<f64> {
        let t = self.symbol(s, "a number")?;
        let parsed = match t.split_once('/') {
            Some((a, b)) => match (a.parse::<f64>(), b.parse::<f64>()) {
                (Ok(a), Ok(b)) if b != 0.0 => Some(a / b),
                _ => None,
            },
            None => t.parse::<f64>().ok(),
        };
        match parsed {
            Some(v) if v.is_finite() => Ok(v),
            _ => {
                let p = s.pos();
                Err(Error::BadNumber {
                    file: self.file.into(),
                    line: p.line,
                    column: p.column,
                    text: t.to_string(),
                })
            }
        }
    }

    /// `(domain name)` or `(problem name)`, the first item of a `define`: whether it is a
    /// domain, and the name.
    fn define_name(&self, first: &Sexp<'_>) -> Result<(bool, Name)> {
        let (kind, name, npos) = self.head(first, "`(domain name)` or `(problem name)`")?;
        let name = match name {
            [n] => self.name(self.symbol(n, "a name")?),
            _ => return self.err(npos, "expected exactly one name"),
        };
        match kind {
            "domain" => Ok((true, name)),
            "problem" => Ok((false, name)),
            _ => self.err(
                npos,
                format!("expected `domain` or `problem`, found `{kind}`"),
            ),
        }
    }

    /// A `define` from its tree.
    #[cfg(test)]
    fn definition(&self, s: &Sexp<'_>) -> Result<Definition> {
        let (h, rest, pos) = self.head(s, "`define`")?;
        if h != "define" {
            return self.err(pos, format!("expected `define`, found `{h}`"));
        }
        let Some(first) = rest.first() else {
            return self.err(pos, "`define` without a name");
        };
        let (is_domain, name) = self.define_name(first)?;
        if is_domain {
            let mut d = self.new_domain(name, pos);
            for s in &rest[1..] {
                let (h, items, spos) = self.head(s, "a domain section")?;
                self.domain_section(&mut d, h, items, spos)?;
            }
            Ok(Definition::Domain(d))
        } else {
            let mut p = self.new_problem(name, pos);
            let mut has_goal = false;
            for s in &rest[1..] {
                let (h, items, spos) = self.head(s, "a problem section")?;
                self.problem_section(&mut p, &mut has_goal, h, items, spos)?;
            }
            self.finish_problem(p, has_goal)
        }
    }

    /// A `define` whose `(`, at `pos`, has just been read from `r`, up to its `)`: the same
    /// checks in the same order as [`definition`](Self::definition) on its tree, reading one
    /// section at a time, and the items of the long sections one at a time.
    fn definition_streamed(&self, r: &mut Reader<'_>, pos: Pos) -> Result<Definition> {
        let Some(h) = r.read() else {
            return self.err(pos, "empty list where `define` was expected");
        };
        let h = self.symbol(&h, "`define`")?;
        if h != "define" {
            return self.err(pos, format!("expected `define`, found `{h}`"));
        }
        let Some(first) = r.read() else {
            return self.err(pos, "`define` without a name");
        };
        let (is_domain, name) = self.define_name(&first)?;
        if is_domain {
            let mut d = self.new_domain(name, pos);
            while let Some(t) = r.next() {
                match t {
                    Token::Close(_) => break,
                    Token::Open(spos) => {
                        if let Some(h) =
                            self.streamed_head(r, &[":predicates", ":types", ":constants"])
                        {
                            let items = Streamed { reader: r };
                            match &*h {
                                ":predicates" => {
                                    for p in items {
                                        d.predicates.push(self.declaration(&p)?);
                                    }
                                }
                                ":types" => d.types.extend(self.typed_list(items, false)?),
                                _ => d.constants.extend(self.typed_list(items, false)?),
                            }
                        } else {
                            let s = r.read_list(spos);
                            let (h, items, spos) = self.head(&s, "a domain section")?;
                            self.domain_section(&mut d, h, items, spos)?;
                        }
                    }
                    Token::Symbol(t, tpos) => {
                        self.head(&Sexp::Symbol(t, tpos), "a domain section")?;
                    }
                }
            }
            Ok(Definition::Domain(shrunk_domain(d)))
        } else {
            let mut p = self.new_problem(name, pos);
            let mut has_goal = false;
            while let Some(t) = r.next() {
                match t {
                    Token::Close(_) => break,
                    Token::Open(spos) => {
                        if let Some(h) = self.streamed_head(r, &[":objects", ":init"]) {
                            let items = Streamed { reader: r };
                            if h == ":objects" {
                                p.objects.extend(self.typed_list(items, false)?);
                            } else {
                                for f in items {
                                    self.init_fact(&mut p, &f)?;
                                }
                            }
                        } else {
                            let s = r.read_list(spos);
                            let (h, items, spos) = self.head(&s, "a problem section")?;
                            self.problem_section(&mut p, &mut has_goal, h, items, spos)?;
                        }
                    }
                    Token::Symbol(t, tpos) => {
                        self.head(&Sexp::Symbol(t, tpos), "a problem section")?;
                    }
                }
            }
            self.finish_problem(p, has_goal)
        }
    }

    /// After the `(` of a section: when its head is one of `heads`, reads and returns it (the
    /// items are then read one at a time); else reads nothing.
    fn streamed_head<'a>(&self, r: &mut Reader<'a>, heads: &[&str]) -> Option<Cow<'a, str>> {
        let h = match r.peek() {
            Some(Token::Symbol(h, _)) if heads.contains(&&**h) => h.clone(),
            _ => return None,
        };
        r.next();
        Some(h)
    }

    fn new_domain(&self, name: Name, pos: Pos) -> Domain {
        Domain {
            name,
            file: self.file.into(),
            pos,
            requirements: Vec::new(),
            types: Vec::new(),
            constants: Vec::new(),
            predicates: Vec::new(),
            functions: Vec::new(),
            actions: Vec::new(),
        }
    }

    /// One section of a domain, `(h rest...)` at `pos`.
    fn domain_section(&self, d: &mut Domain, h: &str, rest: Items<'_, '_>, pos: Pos) -> Result<()> {
        match h {
            ":requirements" => {
                for r in rest {
                    d.requirements.push(self.requirement(r)?);
                }
            }
            ":types" => d.types.extend(self.typed_list(rest, false)?),
            ":constants" => d.constants.extend(self.typed_list(rest, false)?),
            ":predicates" => {
                for p in rest {
                    d.predicates.push(self.declaration(p)?);
                }
            }
            ":functions" => {
                let mut i = 0;
                while i < rest.len() {
                    if matches!(&rest[i], Sexp::Symbol(t, _) if t == "-") {
                        i += 2; // `- number`
                        continue;
                    }
                    d.functions.push(self.declaration(&rest[i])?);
                    i += 1;
                }
            }
            ":action" => d.actions.push(self.action(rest, pos)?),
            _ => return self.err(pos, format!("unknown domain section `{h}`")),
        }
        Ok(())
    }

    fn declaration(&self, s: &Sexp<'_>) -> Result<Declaration> {
        let (name, rest, pos) = self.head(s, "a predicate declaration")?;
        Ok(Declaration {
            name: self.name(name),
            parameters: self.typed_list(rest, true)?,
            pos,
        })
    }

    /// `a b - t c - u d`: names with types (`object` when none). With `vars`, names must be
    /// variables.
    fn typed_list<'a, S: Borrow<Sexp<'a>>>(
        &self,
        items: impl IntoIterator<Item = S>,
        vars: bool,
    ) -> Result<Vec<Typed>> {
        let mut out = Vec::new();
        let mut pending: Vec<(Name, Pos)> = Vec::new();
        let mut items = items.into_iter();
        while let Some(item) = items.next() {
            let item = item.borrow();
            let t = self.symbol(item, "a name")?;
            if t == "-" {
                let Some(ty) = items.next() else {
                    return self.err(item.pos(), "`-` without a type");
                };
                let ty = match ty.borrow() {
                    Sexp::List(inner, p) => match inner.first() {
                        Some(Sexp::Symbol(e, _)) if e == "either" => {
                            return Err(Error::Unsupported {
                                file: self.file.into(),
                                line: p.line,
                                column: p.column,
                                message: "`either` types".into(),
                            });
                        }
                        _ => return self.err(*p, "expected a type name"),
                    },
                    Sexp::Symbol(t, _) => self.name(t),
                };
                if pending.is_empty() {
                    return self.err(item.pos(), "`-` without names before it");
                }
                out.extend(pending.drain(..).map(|(name, pos)| Typed {
                    name,
                    ty: ty.clone(),
                    pos,
                }));
                continue;
            }
            if vars && !t.starts_with('?') {
                return self.err(item.pos(), format!("expected a variable, found `{t}`"));
            }
            if !vars && t.starts_with('?') {
                return self.err(item.pos(), format!("expected a name, found `{t}`"));
            }
            pending.push((self.name(t), item.pos()));
        }
        if !pending.is_empty() {
            let object = self.name("object");
            out.extend(pending.into_iter().map(|(name, pos)| Typed {
                name,
                ty: object.clone(),
                pos,
            }));
        }
        // Kept until grounding: without the spare capacity of a growing vector.
        out.shrink_to_fit();
        Ok(out)
    }

    fn action(&self, rest: Items<'_, '_>, pos: Pos) -> Result<ActionSchema> {
        let Some(name) = rest.first() else {
            return self.err(pos, "`:action` without a name");
        };
        let mut a = ActionSchema {
            name: self.name(self.symbol(name, "an action name")?),
            parameters: Vec::new(),
            precondition: Gd::And(Vec::new()),
            effect: Eff::And(Vec::new()),
            pos,
        };
        let mut i = 1;
        while i < rest.len() {
            let key = self.symbol(&rest[i], "`:parameters`, `:precondition` or `:effect`")?;
            let Some(value) = rest.get(i + 1) else {
                return self.err(rest[i].pos(), format!("`{key}` without a value"));
            };
            match key {
                ":parameters" => a.parameters = self.typed_list(self.list(value, key)?, true)?,
                ":precondition" => a.precondition = self.gd(value)?,
                ":effect" => a.effect = self.eff(value)?,
                _ => return self.err(rest[i].pos(), format!("unknown action key `{key}`")),
            }
            i += 2;
        }
        Ok(a)
    }

    fn term(&self, s: &Sexp<'_>) -> Result<Term> {
        let t = self.symbol(s, "a term")?;
        Ok(if t.starts_with('?') {
            Term::Var(self.name(t))
        } else {
            Term::Name(self.name(t))
        })
    }

    fn atom(&self, s: &Sexp<'_>) -> Result<AtomicFormula> {
        let (p, args, pos) = self.head(s, "an atom")?;
        if p.starts_with('?') || p.starts_with(':') {
            return self.err(pos, format!("expected a predicate, found `{p}`"));
        }
        Ok(AtomicFormula {
            predicate: self.name(p),
            args: each(args, |a| self.term(a))?,
            pos,
        })
    }

    fn gd(&self, s: &Sexp<'_>) -> Result<Gd> {
        let items = self.list(s, "a condition")?;
        if items.is_empty() {
            return Ok(Gd::And(Vec::new()));
        }
        let (h, rest, pos) = self.head(s, "a condition")?;
        let one = |what: &str| -> Result<&Sexp<'_>> {
            match rest {
                [x] => Ok(x),
                _ => self.err(pos, format!("`{what}` takes one argument")),
            }
        };
        Ok(match h {
            "and" => Gd::And(each(rest, |x| self.gd(x))?),
            "or" => Gd::Or(each(rest, |x| self.gd(x))?),
            "not" => Gd::Not(Box::new(self.gd(one("not")?)?)),
            "imply" => match rest {
                [a, b] => Gd::Imply(Box::new(self.gd(a)?), Box::new(self.gd(b)?)),
                _ => return self.err(pos, "`imply` takes two arguments"),
            },
            "exists" | "forall" => match rest {
                [vars, body] => {
                    let vars = self.typed_list(self.list(vars, h)?, true)?;
                    let body = Box::new(self.gd(body)?);
                    if h == "exists" {
                        Gd::Exists(vars, body)
                    } else {
                        Gd::Forall(vars, body)
                    }
                }
                _ => return self.err(pos, format!("`{h}` takes variables and a body")),
            },
            "=" => match rest {
                [a, b] => Gd::Equal(self.term(a)?, self.term(b)?, pos),
                _ => return self.err(pos, "`=` takes two terms"),
            },
            _ => Gd::Atom(self.atom(s)?),
        })
    }

    fn function_name(&self, s: &Sexp<'_>) -> Result<Name> {
        match s {
            Sexp::Symbol(t, _) => Ok(self.name(t)),
            Sexp::List(items, p) => match items.as_slice() {
                [Sexp::Symbol(t, _)] => Ok(self.name(t)),
                _ => Err(Error::Unsupported {
                    file: self.file.into(),
                    line: p.line,
                    column: p.column,
                    message: "functions with arguments".into(),
                }),
            },
        }
    }

    fn eff(&self, s: &Sexp<'_>) -> Result<Eff> {
        let items = self.list(s, "an effect")?;
        if items.is_empty() {
            return Ok(Eff::And(Vec::new()));
        }
        let (h, rest, pos) = self.head(s, "an effect")?;
        Ok(match h {
            "and" => Eff::And(each(rest, |x| self.eff(x))?),
            "not" => match rest {
                [a] => Eff::Del(self.atom(a)?),
                _ => return self.err(pos, "`not` takes one atom"),
            },
            "forall" => match rest {
                [vars, body] => Eff::Forall(
                    self.typed_list(self.list(vars, h)?, true)?,
                    Box::new(self.eff(body)?),
                ),
                _ => return self.err(pos, "`forall` takes variables and a body"),
            },
            "when" => match rest {
                [c, e] => Eff::When(self.gd(c)?, Box::new(self.eff(e)?)),
                _ => return self.err(pos, "`when` takes a condition and an effect"),
            },
            "probabilistic" => {
                if rest.len() % 2 != 0 {
                    return self.err(pos, "`probabilistic` takes pairs of probability and effect");
                }
                let mut branches = Vec::with_capacity(rest.len() / 2);
                let mut total = 0.0;
                for pair in rest.chunks(2) {
                    let p = self.number(&pair[0])?;
                    if !(0.0..=1.0).contains(&p) {
                        return self.err(pair[0].pos(), format!("probability {p} outside [0, 1]"));
                    }
                    total += p;
                    branches.push((p, self.eff(&pair[1])?));
                }
                if total > 1.0 + 1e-9 {
                    return self.err(pos, format!("probabilities sum to {total} > 1"));
                }
                Eff::Probabilistic(branches)
            }
            "increase" | "decrease" => match rest {
                [f, v] => {
                    let amount = self.number(v)?;
                    let sign = if h == "increase" { 1.0 } else { -1.0 };
                    Eff::Increase(self.function_name(f)?, sign * amount, pos)
                }
                _ => return self.err(pos, format!("`{h}` takes a function and a number")),
            },
            "assign" | "scale-up" | "scale-down" => {
                return Err(Error::Unsupported {
                    file: self.file.into(),
                    line: pos.line,
                    column: pos.column,
                    message: format!("`{h}` effects"),
                });
            }
            _ => Eff::Add(self.atom(s)?),
        })
    }

    fn new_problem(&self, name: Name, pos: Pos) -> ProblemDef {
        ProblemDef {
            name,
            file: self.file.into(),
            pos,
            domain: Name::from(""),
            domain_pos: pos,
            objects: Vec::new(),
            init: Vec::new(),
            init_numeric: Vec::new(),
            goal: Gd::And(Vec::new()),
            goal_reward: None,
            metric: None,
        }
    }

    /// One fact of `:init`.
    fn init_fact(&self, p: &mut ProblemDef, f: &Sexp<'_>) -> Result<()> {
        let (fh, fr, fpos) = self.head(f, "an initial fact")?;
        if fh == "=" {
            match fr {
                [fname, v] => p
                    .init_numeric
                    .push((self.function_name(fname)?, self.number(v)?)),
                _ => return self.err(fpos, "`=` takes a function and a number"),
            }
        } else {
            p.init.push(self.atom(f)?);
        }
        Ok(())
    }

    /// One section of a problem, `(h rest...)` at `spos`.
    fn problem_section(
        &self,
        p: &mut ProblemDef,
        has_goal: &mut bool,
        h: &str,
        rest: Items<'_, '_>,
        spos: Pos,
    ) -> Result<()> {
        match (h, rest) {
            (":domain", [d]) => {
                p.domain = self.name(self.symbol(d, "a domain name")?);
                p.domain_pos = d.pos();
            }
            (":objects", _) => p.objects.extend(self.typed_list(rest, false)?),
            (":init", _) => {
                for f in rest {
                    self.init_fact(p, f)?;
                }
            }
            (":goal", [g]) => {
                if *has_goal {
                    return Err(Error::Duplicate {
                        file: self.file.into(),
                        line: spos.line,
                        column: spos.column,
                        what: "section",
                        name: ":goal".into(),
                    });
                }
                *has_goal = true;
                p.goal = self.gd(g)?;
            }
            (":goal-reward", [v]) => p.goal_reward = Some(self.number(v)?),
            (":metric", [sense, expr]) => {
                let maximize = match self.symbol(sense, "`maximize` or `minimize`")? {
                    "maximize" => true,
                    "minimize" => false,
                    other => {
                        return self.err(
                            sense.pos(),
                            format!("expected `maximize` or `minimize`, found `{other}`"),
                        );
                    }
                };
                p.metric = Some(MetricDef {
                    maximize,
                    expression: sexp_text(expr),
                });
            }
            (":requirements", _) => {
                for r in rest {
                    self.requirement(r)?;
                }
            }
            (":horizon", _) => {}
            _ => return self.err(spos, format!("unknown or malformed problem section `{h}`")),
        }
        Ok(())
    }

    /// The checks made once every section of a problem is read.
    fn finish_problem(&self, p: ProblemDef, has_goal: bool) -> Result<Definition> {
        if p.domain.is_empty() {
            return self.err(p.pos, "problem without `(:domain ...)`");
        }
        if !has_goal {
            return Err(Error::NoGoal {
                file: self.file.into(),
                line: p.pos.line,
                column: p.pos.column,
                problem: p.name.into(),
            });
        }
        Ok(Definition::Problem(shrunk_problem(p)))
    }
}

/// `f` of each of `items`, in a vector of their number.
fn each<'s, 'a, T>(items: Items<'s, 'a>, f: impl Fn(&'s Sexp<'a>) -> Result<T>) -> Result<Vec<T>> {
    let mut out = Vec::with_capacity(items.len());
    for x in items {
        out.push(f(x)?);
    }
    Ok(out)
}

/// `d` without the spare capacity of its lists, which were read one item at a time.
fn shrunk_domain(mut d: Domain) -> Domain {
    d.requirements.shrink_to_fit();
    d.types.shrink_to_fit();
    d.constants.shrink_to_fit();
    d.predicates.shrink_to_fit();
    d.functions.shrink_to_fit();
    d.actions.shrink_to_fit();
    d
}

/// `p` without the spare capacity of its lists, which were read one item at a time.
fn shrunk_problem(mut p: ProblemDef) -> ProblemDef {
    p.objects.shrink_to_fit();
    p.init.shrink_to_fit();
    p.init_numeric.shrink_to_fit();
    p
}

/// An s-expression back to text, on one line.
pub(crate) fn sexp_text(s: &Sexp<'_>) -> String {
    match s {
        Sexp::Symbol(t, _) => t.to_string(),
        Sexp::List(items, _) => {
            let inner: Vec<String> = items.iter().map(sexp_text).collect();
            format!("({})", inner.join(" "))
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;
    use proptest::prelude::*;

    const FIXTURES: &[&str] = &[
        include_str!("../../../fixtures/ppddl/elevators/domain.pddl"),
        include_str!("../../../fixtures/ppddl/elevators/p01.pddl"),
        include_str!("../../../fixtures/ppddl/ex-blocksworld/domain.pddl"),
        include_str!("../../../fixtures/ppddl/ex-blocksworld/p02.pddl"),
        include_str!("../../../fixtures/ppddl/search-and-rescue/domain.pddl"),
        include_str!("../../../fixtures/ppddl/search-and-rescue/p01-z4.pddl"),
        include_str!("../../../fixtures/ppddl/tireworld/domain.pddl"),
        include_str!("../../../fixtures/ppddl/tireworld/p01.pddl"),
        include_str!("../../../fixtures/ppddl/triangle-tireworld/p01.pddl"),
    ];

    /// What a parse gives, as text: the definitions (`Debug`) or the error (`Display`, which
    /// names the file, line and column).
    fn outcome(r: Result<Vec<Definition>>) -> String {
        match r {
            Ok(defs) => format!("{defs:#?}"),
            Err(e) => format!("error: {e}"),
        }
    }

    /// Reading one section at a time gives what reading the whole tree gives.
    fn same_as_tree(text: &str) {
        assert_eq!(
            outcome(parse_str(text, "f.pddl")),
            outcome(parse_tree(text, "f.pddl")),
            "{text}"
        );
    }

    #[test]
    fn fixtures_parse_as_from_the_tree() {
        for text in FIXTURES {
            assert!(parse_str(text, "f.pddl").is_ok());
            same_as_tree(text);
        }
        // The IPPC collection too, when it is there (see tests/ippc.rs).
        let root = std::env::var_os("PARASYM_IPPC").map_or_else(
            || Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/ippc"),
            std::path::PathBuf::from,
        );
        for year in ["ippc2006", "ippc2008"] {
            let Ok(dirs) = std::fs::read_dir(root.join(year)) else {
                continue;
            };
            for dir in dirs.flatten() {
                for f in std::fs::read_dir(dir.path())
                    .into_iter()
                    .flatten()
                    .flatten()
                {
                    if let Ok(text) = std::fs::read_to_string(f.path()) {
                        same_as_tree(&text);
                    }
                }
            }
        }
    }

    #[test]
    fn names_are_shared() {
        let defs = parse_str(
            "(define (domain d) (:predicates (p ?x) (q ?x)) \
             (:action a :parameters (?x) :precondition (p ?x) :effect (q ?x)))",
            "d.pddl",
        )
        .unwrap();
        let Definition::Domain(d) = &defs[0] else {
            panic!("a domain")
        };
        let Gd::Atom(pre) = &d.actions[0].precondition else {
            panic!("an atom")
        };
        assert!(std::ptr::eq(
            d.predicates[0].name.as_str(),
            pre.predicate.as_str()
        ));
        assert!(std::ptr::eq(
            d.predicates[0].parameters[0].name.as_str(),
            d.actions[0].parameters[0].name.as_str()
        ));
        assert_eq!(d.predicates[0].parameters[0].ty, "object");
    }

    #[test]
    fn errors_in_streamed_sections_name_file_line_and_column() {
        let cases = [
            // In `:predicates`, `:types`, `:constants`, `:objects`, `:init`.
            (
                "(define (domain d)\n  (:predicates (p) x))",
                2,
                20,
                "expected a list",
            ),
            (
                "(define (domain d)\n  (:types a - (either b c)))",
                2,
                15,
                "unsupported",
            ),
            (
                "(define (domain d)\n  (:constants ?c))",
                2,
                15,
                "expected a name",
            ),
            (
                "(define (problem p) (:domain d)\n (:objects a -))",
                2,
                14,
                "without a type",
            ),
            (
                "(define (problem p) (:domain d)\n (:init (p)\n  (?q)) (:goal (p)))",
                3,
                3,
                "expected a predicate",
            ),
            // Nesting is checked first, before a malformed section earlier in the file.
            (
                "(define (domain d) (:bogus))\n(define",
                2,
                1,
                "never closed",
            ),
        ];
        for (text, line, column, message) in cases {
            let e = parse_str(text, "bad.pddl").unwrap_err().to_string();
            let at = format!("bad.pddl:{line}:{column}: ");
            assert!(e.starts_with(&at) && e.contains(message), "{text}: {e}");
            same_as_tree(text);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        /// Mutated fixtures: the same definitions, or the same error at the same place.
        #[test]
        fn mutated_fixtures_parse_as_from_the_tree(
            which in 0..FIXTURES.len(),
            cuts in prop::collection::vec((0usize..4000, 0usize..8), 1..4),
            insert in prop::sample::select(vec!["(", ")", "-", "?x", "0.5", "", "and", "X", ":init", "(:objects", "(:predicates", "- t", ";"]),
        ) {
            let mut text: Vec<char> = FIXTURES[which].chars().collect();
            for (at, len) in cuts {
                let at = at.min(text.len());
                let end = (at + len).min(text.len());
                text.splice(at..end, insert.chars());
            }
            same_as_tree(&text.into_iter().collect::<String>());
        }
    }
}
