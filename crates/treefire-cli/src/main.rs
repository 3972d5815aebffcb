//! `treefire`: run, inspect and benchmark burning-tree simulations.
//!
//! Errors are printed as one line (`error: …`) on stderr with a non-zero exit.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod bench_fire;
mod bench_rods;
mod plot;
mod render_cmd;
mod run_cmd;
mod tree_cmd;
mod validate_cmd;

/// Interactive wood combustion for botanical tree models (Pirk et al. 2017).
#[derive(Parser)]
#[command(name = "treefire", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a scene headless and write metrics.csv, summary.json and scene.toml.
    Run(run_cmd::RunArgs),
    /// Render a scene headless to PNG frames (and an MP4 when ffmpeg is on the PATH).
    Render(render_cmd::RenderArgs),
    /// Reproduce the evaluation of [P17] §8 and compare with the paper and the real measurements.
    Validate(validate_cmd::ValidateArgs),
    /// Inspect, generate and convert tree files.
    #[command(subcommand)]
    Tree(tree_cmd::TreeCommand),
    /// Measure performance.
    #[command(subcommand)]
    Bench(BenchCommand),
}

#[derive(Subcommand)]
enum BenchCommand {
    /// The fire solver alone: ms per step by stage at 64³ velocity + 128³ scalars.
    Fire(bench_fire::BenchFireArgs),
    /// Rod solver: ms per 30 ms frame at 1k, 9k and 23k particles, one and two threads.
    Rods(bench_rods::BenchRodsArgs),
}

fn main() -> ExitCode {
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into());
        let at = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        eprintln!("error: internal error (a bug, please report): {}{at}", msg.replace('\n', " "));
    }));
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(a) => run_cmd::run(&a),
        Command::Render(a) => render_cmd::run(&a),
        Command::Validate(a) => validate_cmd::run(&a),
        Command::Tree(t) => tree_cmd::run(t),
        Command::Bench(BenchCommand::Fire(a)) => bench_fire::run(&a),
        Command::Bench(BenchCommand::Rods(a)) => bench_rods::run(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
            ExitCode::FAILURE
        }
    }
}
