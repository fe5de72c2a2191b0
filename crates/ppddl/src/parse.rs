//! PPDDL 1.0 text to [`Definition`]s, as the IPPC files use it.

use std::path::Path;

use crate::ast::{
    ActionSchema, AtomicFormula, Declaration, Definition, Domain, Eff, Gd, MetricDef, ProblemDef,
    Term, Typed,
};
use crate::sexp::{Pos, Sexp, read_all};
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
pub fn parse_str(text: &str, file: &str) -> Result<Vec<Definition>> {
    let p = Parser { file };
    read_all(text, file)?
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
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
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
            problem: prob.name.clone(),
            wanted: prob.domain.clone(),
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
}

type Items<'s> = &'s [Sexp];

impl Parser<'_> {
    fn err<T>(&self, pos: Pos, message: impl Into<String>) -> Result<T> {
        Err(Error::Syntax {
            file: self.file.into(),
            line: pos.line,
            column: pos.column,
            message: message.into(),
        })
    }

    fn list<'s>(&self, s: &'s Sexp, what: &str) -> Result<Items<'s>> {
        match s {
            Sexp::List(items, _) => Ok(items),
            Sexp::Symbol(t, p) => self.err(*p, format!("expected a list for {what}, found `{t}`")),
        }
    }

    fn symbol<'s>(&self, s: &'s Sexp, what: &str) -> Result<&'s str> {
        match s {
            Sexp::Symbol(t, _) => Ok(t),
            Sexp::List(_, p) => self.err(*p, format!("expected {what}, found a list")),
        }
    }

    fn head<'s>(&self, s: &'s Sexp, what: &str) -> Result<(&'s str, Items<'s>, Pos)> {
        let items = self.list(s, what)?;
        match items.first() {
            Some(h) => Ok((self.symbol(h, what)?, &items[1..], s.pos())),
            None => self.err(s.pos(), format!("empty list where {what} was expected")),
        }
    }

    fn requirement(&self, s: &Sexp) -> Result<String> {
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

    fn number(&self, s: &Sexp) -> Result<f64> {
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

    fn definition(&self, s: &Sexp) -> Result<Definition> {
        let (h, rest, pos) = self.head(s, "`define`")?;
        if h != "define" {
            return self.err(pos, format!("expected `define`, found `{h}`"));
        }
        let Some(first) = rest.first() else {
            return self.err(pos, "`define` without a name");
        };
        let (kind, name, npos) = self.head(first, "`(domain name)` or `(problem name)`")?;
        let name = match name {
            [n] => self.symbol(n, "a name")?.to_string(),
            _ => return self.err(npos, "expected exactly one name"),
        };
        match kind {
            "domain" => Ok(Definition::Domain(self.domain(name, &rest[1..], pos)?)),
            "problem" => Ok(Definition::Problem(self.problem(name, &rest[1..], pos)?)),
            _ => self.err(
                npos,
                format!("expected `domain` or `problem`, found `{kind}`"),
            ),
        }
    }

    fn domain(&self, name: String, sections: Items<'_>, pos: Pos) -> Result<Domain> {
        let mut d = Domain {
            name,
            file: self.file.into(),
            pos,
            requirements: Vec::new(),
            types: Vec::new(),
            constants: Vec::new(),
            predicates: Vec::new(),
            functions: Vec::new(),
            actions: Vec::new(),
        };
        for s in sections {
            let (h, rest, pos) = self.head(s, "a domain section")?;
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
        }
        Ok(d)
    }

    fn declaration(&self, s: &Sexp) -> Result<Declaration> {
        let (name, rest, pos) = self.head(s, "a predicate declaration")?;
        Ok(Declaration {
            name: name.to_string(),
            parameters: self.typed_list(rest, true)?,
            pos,
        })
    }

    /// `a b - t c - u d`: names with types (`object` when none). With `vars`, names must be
    /// variables.
    fn typed_list(&self, items: Items<'_>, vars: bool) -> Result<Vec<Typed>> {
        let mut out = Vec::new();
        let mut pending: Vec<(String, Pos)> = Vec::new();
        let mut i = 0;
        while i < items.len() {
            let t = self.symbol(&items[i], "a name")?;
            if t == "-" {
                let Some(ty) = items.get(i + 1) else {
                    return self.err(items[i].pos(), "`-` without a type");
                };
                let ty = match ty {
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
                    Sexp::Symbol(t, _) => t.clone(),
                };
                if pending.is_empty() {
                    return self.err(items[i].pos(), "`-` without names before it");
                }
                out.extend(pending.drain(..).map(|(name, pos)| Typed {
                    name,
                    ty: ty.clone(),
                    pos,
                }));
                i += 2;
                continue;
            }
            if vars && !t.starts_with('?') {
                return self.err(items[i].pos(), format!("expected a variable, found `{t}`"));
            }
            if !vars && t.starts_with('?') {
                return self.err(items[i].pos(), format!("expected a name, found `{t}`"));
            }
            pending.push((t.to_string(), items[i].pos()));
            i += 1;
        }
        out.extend(pending.into_iter().map(|(name, pos)| Typed {
            name,
            ty: "object".into(),
            pos,
        }));
        Ok(out)
    }

    fn action(&self, rest: Items<'_>, pos: Pos) -> Result<ActionSchema> {
        let Some(name) = rest.first() else {
            return self.err(pos, "`:action` without a name");
        };
        let mut a = ActionSchema {
            name: self.symbol(name, "an action name")?.to_string(),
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

    fn term(&self, s: &Sexp) -> Result<Term> {
        let t = self.symbol(s, "a term")?;
        Ok(if t.starts_with('?') {
            Term::Var(t.to_string())
        } else {
            Term::Name(t.to_string())
        })
    }

    fn atom(&self, s: &Sexp) -> Result<AtomicFormula> {
        let (p, args, pos) = self.head(s, "an atom")?;
        if p.starts_with('?') || p.starts_with(':') {
            return self.err(pos, format!("expected a predicate, found `{p}`"));
        }
        Ok(AtomicFormula {
            predicate: p.to_string(),
            args: args.iter().map(|a| self.term(a)).collect::<Result<_>>()?,
            pos,
        })
    }

    fn gd(&self, s: &Sexp) -> Result<Gd> {
        let items = self.list(s, "a condition")?;
        if items.is_empty() {
            return Ok(Gd::And(Vec::new()));
        }
        let (h, rest, pos) = self.head(s, "a condition")?;
        let one = |what: &str| -> Result<&Sexp> {
            match rest {
                [x] => Ok(x),
                _ => self.err(pos, format!("`{what}` takes one argument")),
            }
        };
        Ok(match h {
            "and" => Gd::And(rest.iter().map(|x| self.gd(x)).collect::<Result<_>>()?),
            "or" => Gd::Or(rest.iter().map(|x| self.gd(x)).collect::<Result<_>>()?),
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

    fn function_name(&self, s: &Sexp) -> Result<String> {
        match s {
            Sexp::Symbol(t, _) => Ok(t.clone()),
            Sexp::List(items, p) => match items.as_slice() {
                [Sexp::Symbol(t, _)] => Ok(t.clone()),
                _ => Err(Error::Unsupported {
                    file: self.file.into(),
                    line: p.line,
                    column: p.column,
                    message: "functions with arguments".into(),
                }),
            },
        }
    }

    fn eff(&self, s: &Sexp) -> Result<Eff> {
        let items = self.list(s, "an effect")?;
        if items.is_empty() {
            return Ok(Eff::And(Vec::new()));
        }
        let (h, rest, pos) = self.head(s, "an effect")?;
        Ok(match h {
            "and" => Eff::And(rest.iter().map(|x| self.eff(x)).collect::<Result<_>>()?),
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
                let mut branches = Vec::new();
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

    fn problem(&self, name: String, sections: Items<'_>, pos: Pos) -> Result<ProblemDef> {
        let mut p = ProblemDef {
            name,
            file: self.file.into(),
            pos,
            domain: String::new(),
            domain_pos: pos,
            objects: Vec::new(),
            init: Vec::new(),
            init_numeric: Vec::new(),
            goal: Gd::And(Vec::new()),
            goal_reward: None,
            metric: None,
        };
        let mut has_goal = false;
        for s in sections {
            let (h, rest, spos) = self.head(s, "a problem section")?;
            match (h, rest) {
                (":domain", [d]) => {
                    p.domain = self.symbol(d, "a domain name")?.to_string();
                    p.domain_pos = d.pos();
                }
                (":objects", _) => p.objects.extend(self.typed_list(rest, false)?),
                (":init", _) => {
                    for f in rest {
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
                    }
                }
                (":goal", [g]) => {
                    if has_goal {
                        return Err(Error::Duplicate {
                            file: self.file.into(),
                            line: spos.line,
                            column: spos.column,
                            what: "section",
                            name: ":goal".into(),
                        });
                    }
                    has_goal = true;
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
        }
        if p.domain.is_empty() {
            return self.err(pos, "problem without `(:domain ...)`");
        }
        if !has_goal {
            return Err(Error::NoGoal {
                file: self.file.into(),
                line: pos.line,
                column: pos.column,
                problem: p.name,
            });
        }
        Ok(p)
    }
}

/// An s-expression back to text, on one line.
pub(crate) fn sexp_text(s: &Sexp) -> String {
    match s {
        Sexp::Symbol(t, _) => t.clone(),
        Sexp::List(items, _) => {
            let inner: Vec<String> = items.iter().map(sexp_text).collect();
            format!("({})", inner.join(" "))
        }
    }
}
