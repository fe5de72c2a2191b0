//! Parses a PPDDL domain and problem and prints them back with this crate's writer:
//! `cargo run -p ppddl --example rewrite -- DOMAIN [PROBLEM]`.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(first) = args.first() else {
        return Err("usage: rewrite DOMAIN [PROBLEM]".into());
    };
    let second = args.get(1).map(std::path::Path::new);
    let (d, p) = ppddl::load(std::path::Path::new(first), second)?;
    print!("{}", ppddl::domain_text(&d));
    print!("{}", ppddl::problem_text(&p));
    Ok(())
}
