//! The `mocap-interp` command line: parses arguments and dispatches to
//! `cli/*`. With no command it runs `report report.toml`.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// The long help's first lines, naming the schemes from the registry.
fn long_about() -> String {
    let titles: Vec<&str> = mocap_interp::Scheme::ALL
        .map(|scheme| scheme.title())
        .to_vec();
    let (last, others) = titles.split_last().expect("the registry has schemes");
    format!(
        "Keeps every (N+1)-th frame of a motion as a keyframe and rebuilds the dropped frames \
         with {} or {last} interpolation. With no command, runs `report report.toml`.",
        others.join(", ")
    )
}

#[derive(Parser)]
#[command(
    name = "mocap-interp",
    version,
    about = "Motion-capture keyframe interpolation for CMU ASF/AMC files",
    long_about = long_about()
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Interpolate a motion from its keyframes and write the result as AMC (or BVH).
    Interpolate(cli::interpolate::Args),
    /// Write a motion as BVH (for Blender and other tools), or as AMC.
    Convert(cli::convert::Args),
    /// Print a skeleton's bones and dofs, and a motion's frame count.
    Info(cli::info::Args),
    /// Produce everything a spec (report.toml) declares.
    Report(cli::report::Args),
    /// Draw one joint-angle graph (input and schemes) without a spec.
    Plot(cli::plot::Args),
    /// Render a motion, or two overlaid (red and green), to PNGs and an MP4.
    Render(cli::render::Args),
    /// Measure any AMC file against the input with the report's error figures.
    Compare(cli::compare::Args),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => {
            // Help and version go to stdout and succeed; usage errors exit 1.
            let _ = error.print();
            return match error.use_stderr() {
                true => ExitCode::FAILURE,
                false => ExitCode::SUCCESS,
            };
        }
    };
    if let Err(error) = mocap_interp::output::remove_temporaries_on_signals() {
        eprintln!(
            "warning: cannot watch for Ctrl-C ({error}); an interrupted run may leave temporary files"
        );
    }
    let result = match cli.command {
        Some(Command::Interpolate(args)) => cli::interpolate::run(args),
        Some(Command::Convert(args)) => cli::convert::run(args),
        Some(Command::Info(args)) => cli::info::run(args),
        Some(Command::Report(args)) => cli::report::run(args),
        Some(Command::Plot(args)) => cli::plot::run(args),
        Some(Command::Render(args)) => cli::render::run(args),
        Some(Command::Compare(args)) => cli::compare::run(args),
        None => cli::report::run(cli::report::Args::default()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {}", cli::error_message(&error));
            cli::exit_status(&error)
        }
    }
}
