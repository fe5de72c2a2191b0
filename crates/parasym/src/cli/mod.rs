//! Subcommands of the `parasym` binary, one module each.

pub mod solve;
