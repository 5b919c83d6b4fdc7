//! `vena`: thin glue over the Vena crates. `vena [FILE]` opens a model; `vena info|convert|render|centerline …` work
//! headless. Errors print their whole chain on one line and exit with status 2.

mod anatomy;
mod case;
mod cli;
mod info;
mod legend;
mod load;
mod measure;
mod render;

use std::process::ExitCode;

use clap::Parser;

use cli::{Cli, Command};

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Info(args)) => info::run(&args),
        Some(Command::Convert(args)) => load::convert(&args),
        Some(Command::Render(args)) => render::run(&args),
        Some(Command::Subdivide(args)) => load::subdivide(&args),
        Some(Command::Centerline(args)) => anatomy::centerline(&args),
        Some(Command::Branches(args)) => anatomy::branches(&args),
        Some(Command::Pick(args)) => measure::pick(&args),
        Some(Command::Measure(args)) => measure::measure(&args),
        Some(Command::Case(args)) => case::run(&args),
        None => vena_app::run(vena_app::RunOptions { file: cli.file, frames: cli.frames, frame_log: cli.frame_log }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("vena: {e:#}");
            ExitCode::from(2)
        }
    }
}
