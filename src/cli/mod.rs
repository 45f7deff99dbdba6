//! Subcommands. Each returns `Ok(())` or an error whose text goes to stderr
//! with exit code 1; clap's own usage errors exit with 2.

mod check;
mod output;
mod plan;
mod run;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Simulation-in-the-loop harness for iterative-steering navigation.
#[derive(Debug, Parser)]
#[command(name = "itersteer", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan a minimum-time velocity profile with the MTC planner.
    Plan(Box<plan::PlanArgs>),
    /// Validate a world file and summarize it.
    Check(check::CheckArgs),
    /// Run a world in closed loop and judge it against its criteria.
    Run(run::RunArgs),
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Plan(args) => plan::run(*args).map(|()| true),
        Command::Check(args) => check::run(args).map(|()| true),
        Command::Run(args) => run::run(args),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(3),
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
