//! `treefire`: run, inspect and benchmark burning-tree simulations.
//!
//! Errors are printed as one line (`error: …`) on stderr with a non-zero exit.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cmd;
mod fault;
mod interrupt;
mod plot;
mod progress;
mod view;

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
    Run(cmd::run::RunArgs),
    /// Run every combination of scene values (--set KEY=V1,V2,…) and combine the summaries into one CSV.
    Sweep(cmd::sweep::SweepArgs),
    /// The interactive viewer: orbit, ignite, drag, wind, Table 2 sliders, timings.
    View(view::ViewArgs),
    /// Render a scene headless to PNG frames (and an MP4 when ffmpeg is on the PATH).
    Render(cmd::render::RenderArgs),
    /// Reproduce the evaluation of [P17 §8] and compare with the paper and the real measurements.
    Validate(cmd::validate::ValidateArgs),
    /// Inspect, generate and convert tree files.
    #[command(subcommand)]
    Tree(cmd::tree::TreeCommand),
    /// Measure performance: with no subcommand, the scenes of [P17 Table 1] (TF, TT, TC per frame).
    Bench(cmd::bench::BenchArgs),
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
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(e),
    };
    if matches!(cli.command, Command::View(_) | Command::Render(_)) {
        private_runtime_dir();
    }
    let result = match cli.command {
        Command::Run(a) => cmd::run::run(&a),
        Command::Sweep(a) => cmd::sweep::run(&a),
        Command::View(a) => view::run(&a),
        Command::Render(a) => cmd::render::run(&a),
        Command::Validate(a) => cmd::validate::run(&a),
        Command::Tree(t) => cmd::tree::run(t),
        Command::Bench(a) => cmd::bench::run(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if let Some(i) = e.downcast_ref::<interrupt::Interrupted>() {
                eprintln!("error: {i}");
                return ExitCode::from(i.signal.exit_code());
            }
            eprintln!("error: {}", one_line(&e));
            ExitCode::FAILURE
        }
    }
}

/// Mesa's and winit's Wayland/X code print `error: XDG_RUNTIME_DIR is invalid or
/// not set in the environment.` on every adapter they open when the variable is
/// missing (a headless or `su` shell). Where it is unset or not a folder, point it
/// at a private `treefire-runtime-UID` folder under the temporary directory
/// (mode 0700, as the XDG spec asks). Runs before any thread starts.
fn private_runtime_dir() {
    let ok = std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| std::path::Path::new(&d).is_dir());
    if ok {
        return;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
        let uid = std::fs::metadata("/proc/self").map(|m| m.uid()).unwrap_or(0);
        let dir = std::env::temp_dir().join(format!("treefire-runtime-{uid}"));
        let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
        let mine = std::fs::metadata(&dir).is_ok_and(|m| m.is_dir() && m.uid() == uid);
        if mine {
            let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
            // `main` calls this before any other thread exists.
            std::env::set_var("XDG_RUNTIME_DIR", &dir);
        }
    }
}

/// Help and version as clap prints them; any other command-line error as one
/// line (`error: …`, with clap's tip if it has one) and exit status 2.
fn usage_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
        let _ = e.print();
        return ExitCode::SUCCESS;
    }
    if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
        let _ = e.print();
        return ExitCode::from(2);
    }
    let text = e.render().to_string();
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    let mut msg = lines.next().unwrap_or("error: bad command line").to_string();
    if let Some(tip) = lines.find(|l| l.starts_with("tip:")) {
        msg.push_str("; ");
        msg.push_str(tip);
    }
    if !msg.starts_with("error:") {
        msg = format!("error: {msg}");
    }
    eprintln!("{msg} (treefire --help)");
    ExitCode::from(2)
}

/// The error and its causes on one line, each cause once (errors that print
/// their source inside their own message would otherwise repeat it).
pub(crate) fn one_line(e: &anyhow::Error) -> String {
    let mut msg = String::new();
    for cause in e.chain() {
        let s = cause.to_string().replace('\n', " ");
        if !msg.contains(&s) {
            if !msg.is_empty() {
                msg.push_str(": ");
            }
            msg.push_str(&s);
        }
    }
    msg
}
