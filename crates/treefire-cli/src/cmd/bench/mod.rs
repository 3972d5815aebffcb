//! `treefire bench`: with no subcommand the scenes of [P17 Table 1]
//! ([`table1`]); `bench fire` the fire solver alone ([`fire`]); `bench rods`
//! the rod solver ([`rods`]).

use anyhow::Result;
use clap::Subcommand;

pub mod fire;
pub mod rods;
pub mod table1;

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct BenchArgs {
    #[command(subcommand)]
    command: Option<BenchCommand>,
    #[command(flatten)]
    table: table1::BenchTableArgs,
}

#[derive(Subcommand)]
enum BenchCommand {
    /// The fire solver alone: ms per step by stage at 64³ velocity + 128³ scalars.
    Fire(fire::BenchFireArgs),
    /// Rod solver: ms per 30 ms frame at 1k, 9k and 23k particles, one and two threads.
    Rods(rods::BenchRodsArgs),
}

pub fn run(args: &BenchArgs) -> Result<()> {
    match &args.command {
        Some(BenchCommand::Fire(a)) => fire::run(a),
        Some(BenchCommand::Rods(a)) => rods::run(a),
        None => table1::run(&args.table),
    }
}
