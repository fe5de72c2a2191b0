//! `parasym inspect MODEL`: partitions, symbols and operators in words; with `--inter FROM
//! NEXT`, the paper's skill intersection Inter(o_i, θ, o_j, Z) over θ instead.

use std::path::PathBuf;

use clap::Args;

/// Arguments of `parasym inspect`.
#[derive(Debug, Args)]
pub struct InspectArgs {
    /// A model written by `parasym learn`.
    pub model: PathBuf,
    /// Print Inter(o_i, θ, o_j, Z) of Definition 3 instead: the chance that operator NEXT can
    /// run after operator FROM's skill ran with θ, from the data's start states where FROM can
    /// run, by Monte Carlo on the model's images, over a grid of θ (operator names as
    /// `parasym inspect` lists them).
    #[arg(long, num_args = 2, value_names = ["FROM", "NEXT"])]
    pub inter: Option<Vec<String>>,
    /// With `--inter`: θ values per dimension of FROM's skill.
    #[arg(long, default_value_t = 21, requires = "inter")]
    pub points: usize,
    /// With `--inter`: Monte-Carlo draws per θ.
    #[arg(long, default_value_t = 1000, requires = "inter")]
    pub samples: usize,
    /// With `--inter`: the seed of the draws.
    #[arg(long, default_value_t = 0, requires = "inter")]
    pub seed: u64,
}

/// Runs `parasym inspect`.
///
/// # Errors
/// For a bad model file, an operator the model lacks, or bad `--inter` settings.
pub fn run(args: &InspectArgs) -> anyhow::Result<()> {
    let learned = super::load_model(&args.model)?;
    let text = match args.inter.as_deref() {
        Some([from, next]) => {
            let params = parasym::inspect::InterParams {
                points: args.points,
                samples: args.samples,
                seed: args.seed,
            };
            let curve = parasym::inspect::inter_curve(&learned, from, next, &params)?;
            parasym::inspect::write_inter(from, next, &curve)
        }
        _ => parasym::inspect::describe(&learned),
    };
    super::emit(&text)?;
    Ok(())
}
