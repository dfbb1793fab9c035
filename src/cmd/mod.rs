//! Subcommands, one module each.

pub mod generate;
pub mod run;
pub mod train;
pub mod viz;
