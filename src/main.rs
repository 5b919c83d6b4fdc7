//! `vena`: thin glue over the Vena crates. `vena [FILE]` opens a model; `vena info|convert|render|centreline|compare|sections …` work
//! headless. Errors print their whole chain on one line and exit with status 2.

mod anatomy;
mod case;
mod cli;
mod compare;
mod info;
mod legend;
mod load;
mod measure;
mod morphometry;
mod render;
mod sections;
mod segment;

use std::process::ExitCode;

use clap::Parser;

use cli::{Cli, Command};

fn main() -> ExitCode {
    quiet_vulkan_device_select();
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Info(args)) => info::run(&args),
        Some(Command::Convert(args)) => load::convert(&args),
        Some(Command::Render(args)) => render::run(&args),
        Some(Command::Subdivide(args)) => load::subdivide(&args),
        Some(Command::Centreline(args)) => anatomy::centreline(&args),
        Some(Command::Branches(args)) => anatomy::branches(&args),
        Some(Command::Pick(args)) => measure::pick(&args),
        Some(Command::Measure(args)) => measure::measure(&args),
        Some(Command::Compare(args)) => compare::run(&args),
        Some(Command::Sections(args)) => sections::run(&args),
        Some(Command::Segment(args)) => segment::run(&args),
        Some(Command::Case(args)) => case::run(&args),
        None => vena_app::run(vena_app::RunOptions { file: cli.file, frames: cli.frames, frame_log: cli.frame_log }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("vena: {}", one_line(&e));
            ExitCode::from(2)
        }
    }
}

/// The error and its causes on one line, leaving out a cause the line already says (an error
/// that quotes its source would otherwise print it twice: "…: File exists (os error 17): File
/// exists (os error 17)").
fn one_line(e: &anyhow::Error) -> String {
    let mut text = e.to_string();
    for cause in e.chain().skip(1) {
        let cause = cause.to_string();
        if !text.contains(&cause) {
            text.push_str(": ");
            text.push_str(&cause);
        }
    }
    text
}

/// Mesa's device-select Vulkan layer connects to Wayland while listing GPUs, and libwayland
/// prints "error: XDG_RUNTIME_DIR is invalid or not set" twice where there is no desktop session
/// (a server, CI, an ssh login). Vena ranks the adapters itself, so there the layer is turned off
/// (`NODEVICE_SELECT`, Mesa's own switch); with a session it stays as the user has it.
fn quiet_vulkan_device_select() {
    let session = std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| std::path::Path::new(&d).is_dir());
    if !session && std::env::var_os("NODEVICE_SELECT").is_none() {
        // SAFETY: the first thing main does, before any thread exists that could read the
        // environment at the same time.
        #[allow(unsafe_code)]
        unsafe {
            std::env::set_var("NODEVICE_SELECT", "1")
        };
    }
}
