//! Parsed PPDDL back to text: [`Domain`] and [`ProblemDef`] with a readable, stable layout.
//! Parsing the output gives the same definitions (probabilities are printed with the shortest
//! decimal that reads back as the same `f64`).

use std::fmt::Write;

use crate::ast::{AtomicFormula, Domain, Eff, Gd, ProblemDef, Term, Typed};

fn typed(list: &[Typed]) -> String {
    list.iter()
        .map(|t| format!("{} - {}", t.name, t.ty))
        .collect::<Vec<_>>()
        .join(" ")
}

fn atom(a: &AtomicFormula) -> String {
    let mut s = format!("({}", a.predicate);
    for t in &a.args {
        s.push(' ');
        s.push_str(t.text());
    }
    s.push(')');
    s
}

fn term(t: &Term) -> &str {
    t.text()
}

/// A condition as PPDDL text, on one line.
pub fn gd_text(g: &Gd) -> String {
    let join = |gs: &[Gd]| gs.iter().map(gd_text).collect::<Vec<_>>().join(" ");
    match g {
        Gd::And(gs) if gs.is_empty() => "(and)".into(),
        Gd::And(gs) => format!("(and {})", join(gs)),
        Gd::Or(gs) if gs.is_empty() => "(or)".into(),
        Gd::Or(gs) => format!("(or {})", join(gs)),
        Gd::Not(x) => format!("(not {})", gd_text(x)),
        Gd::Imply(a, b) => format!("(imply {} {})", gd_text(a), gd_text(b)),
        Gd::Exists(v, b) => format!("(exists ({}) {})", typed(v), gd_text(b)),
        Gd::Forall(v, b) => format!("(forall ({}) {})", typed(v), gd_text(b)),
        Gd::Equal(a, b, _) => format!("(= {} {})", term(a), term(b)),
        Gd::Atom(a) => atom(a),
    }
}

fn eff_text(e: &Eff, indent: usize, out: &mut String) {
    let pad = " ".repeat(indent);
    match e {
        Eff::And(es) if es.is_empty() => {
            let _ = write!(out, "{pad}(and)");
        }
        Eff::And(es) => {
            let _ = writeln!(out, "{pad}(and");
            for x in es {
                eff_text(x, indent + 2, out);
                out.push('\n');
            }
            let _ = write!(out, "{pad})");
        }
        Eff::Add(a) => {
            let _ = write!(out, "{pad}{}", atom(a));
        }
        Eff::Del(a) => {
            let _ = write!(out, "{pad}(not {})", atom(a));
        }
        Eff::Forall(v, b) => {
            let _ = writeln!(out, "{pad}(forall ({})", typed(v));
            eff_text(b, indent + 2, out);
            let _ = write!(out, ")");
        }
        Eff::When(c, b) => {
            let _ = writeln!(out, "{pad}(when {}", gd_text(c));
            eff_text(b, indent + 2, out);
            let _ = write!(out, ")");
        }
        Eff::Probabilistic(bs) => {
            let _ = writeln!(out, "{pad}(probabilistic");
            for (p, x) in bs {
                let _ = writeln!(out, "{pad}  {p:?}");
                eff_text(x, indent + 4, out);
                out.push('\n');
            }
            let _ = write!(out, "{pad})");
        }
        Eff::Increase(f, v, _) => {
            if *v < 0.0 {
                let _ = write!(out, "{pad}(decrease ({f}) {:?})", -v);
            } else {
                let _ = write!(out, "{pad}(increase ({f}) {v:?})");
            }
        }
    }
}

/// The domain as PPDDL text.
pub fn domain_text(d: &Domain) -> String {
    let mut out = format!("(define (domain {})\n", d.name);
    if !d.requirements.is_empty() {
        let _ = writeln!(out, "  (:requirements {})", d.requirements.join(" "));
    }
    if !d.types.is_empty() {
        let _ = writeln!(out, "  (:types {})", typed(&d.types));
    }
    if !d.constants.is_empty() {
        let _ = writeln!(out, "  (:constants {})", typed(&d.constants));
    }
    let _ = writeln!(out, "  (:predicates");
    for p in &d.predicates {
        let params = typed(&p.parameters);
        let sep = if params.is_empty() { "" } else { " " };
        let _ = writeln!(out, "    ({}{sep}{params})", p.name);
    }
    let _ = writeln!(out, "  )");
    if !d.functions.is_empty() {
        let _ = writeln!(out, "  (:functions");
        for f in &d.functions {
            let params = typed(&f.parameters);
            let sep = if params.is_empty() { "" } else { " " };
            let _ = writeln!(out, "    ({}{sep}{params})", f.name);
        }
        let _ = writeln!(out, "  )");
    }
    for a in &d.actions {
        let _ = writeln!(out, "  (:action {}", a.name);
        let _ = writeln!(out, "    :parameters ({})", typed(&a.parameters));
        let _ = writeln!(out, "    :precondition {}", gd_text(&a.precondition));
        let _ = writeln!(out, "    :effect");
        eff_text(&a.effect, 6, &mut out);
        let _ = writeln!(out, "\n  )");
    }
    out.push_str(")\n");
    out
}

/// The problem as PPDDL text.
pub fn problem_text(p: &ProblemDef) -> String {
    let mut out = format!("(define (problem {})\n  (:domain {})\n", p.name, p.domain);
    if !p.objects.is_empty() {
        let _ = writeln!(out, "  (:objects {})", typed(&p.objects));
    }
    let _ = write!(out, "  (:init");
    for a in &p.init {
        let _ = write!(out, "\n    {}", atom(a));
    }
    for (f, v) in &p.init_numeric {
        let _ = write!(out, "\n    (= ({f}) {v:?})");
    }
    let _ = writeln!(out, ")");
    let _ = writeln!(out, "  (:goal {})", gd_text(&p.goal));
    if let Some(r) = p.goal_reward {
        let _ = writeln!(out, "  (:goal-reward {r:?})");
    }
    if let Some(m) = &p.metric {
        let sense = if m.maximize { "maximize" } else { "minimize" };
        let _ = writeln!(out, "  (:metric {sense} {})", m.expression);
    }
    out.push_str(")\n");
    out
}
