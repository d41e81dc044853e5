//! The `mocap-interp` command line: parses arguments and dispatches to
//! `cli/*`. With no command it runs `report report.toml`.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "mocap-interp",
    version,
    about = "Motion-capture keyframe interpolation for CMU ASF/AMC files",
    long_about = "Keeps every (N+1)-th frame of a motion as a keyframe and rebuilds the \
                  dropped frames with linear Euler, Bezier Euler, SLERP or Bezier SLERP \
                  interpolation. With no command, runs `report report.toml`."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Interpolate a motion from its keyframes and write the result as AMC.
    Interpolate(cli::interpolate::Args),
    /// Print a skeleton's bones and dofs, and a motion's frame count.
    Info(cli::info::Args),
    /// Produce everything a spec (report.toml) declares.
    Report(cli::report::Args),
    /// Draw one joint-angle graph (input and schemes) without a spec.
    Plot(cli::plot::Args),
    /// Render a motion, or two overlaid (red and green), to PNGs and an MP4.
    Render(cli::render::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Interpolate(args)) => cli::interpolate::run(args),
        Some(Command::Info(args)) => cli::info::run(args),
        Some(Command::Report(args)) => cli::report::run(args),
        Some(Command::Plot(args)) => cli::plot::run(args),
        Some(Command::Render(args)) => cli::render::run(args),
        None => cli::report::run(cli::report::Args::default()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::FAILURE
        }
    }
}
