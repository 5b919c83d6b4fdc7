//! The command line: `vena [FILE]` and the headless subcommands.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(name = "vena", version, about = "A fast, dependable viewer for surface models of blood vessels")]
#[command(args_conflicts_with_subcommands = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// A model to open (OBJ, STL, PLY, VTK, VTP); without one, the built-in sample vessel tree.
    pub file: Option<PathBuf>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print what a model file holds: counts, groups, components, edges, bounds, area, volume.
    Info(InfoArgs),
    /// Convert a model between OBJ, STL and PLY (chosen by the output's extension).
    Convert(ConvertArgs),
}

/// How files are read; shared by every subcommand that loads.
#[derive(Debug, Args, Clone)]
pub struct LoadArgs {
    /// Keep the file's face winding instead of turning every surface outward.
    #[arg(long)]
    pub keep_winding: bool,
    /// Use the file's normals where it has one per vertex (default: compute them).
    #[arg(long)]
    pub file_normals: bool,
}

#[derive(Debug, Args)]
pub struct InfoArgs {
    /// Model files; `sample` names the built-in sample.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Print JSON (one object per file, in an array) for scripts.
    #[arg(long)]
    pub json: bool,
    /// Also print how long each step of loading took.
    #[arg(long)]
    pub timings: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

#[derive(Debug, Args)]
pub struct ConvertArgs {
    pub input: PathBuf,
    /// Output file: .obj, .stl or .ply.
    pub output: PathBuf,
    /// Write the text variant of STL or PLY (default: binary).
    #[arg(long)]
    pub ascii: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}
