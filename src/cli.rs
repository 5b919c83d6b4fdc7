//! The command line: `vena [FILE]` and the headless subcommands.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(
    name = "vena",
    version,
    about = "A fast, dependable viewer for blood vessels: surface models (OBJ, STL, PLY, VTK, VTP) and segmentation volumes (NIfTI, NRRD, MetaImage, VTI)"
)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// A model to open: a surface (OBJ, STL, PLY, VTK, VTP) or a segmentation volume (.nii, .nii.gz,
    /// .nrrd, .nhdr, .seg.nrrd, .mha, .mhd, .vti), shown as one surface per label; `sample` or
    /// nothing opens the built-in sample vessel tree.
    pub file: Option<PathBuf>,
    /// Benchmark: once the model is shown, draw this many frames while turning it, print the mean
    /// frame time, and quit.
    #[arg(long)]
    pub frames: Option<u32>,
    /// Append one JSON object per frame to FILE: t, frame_ms, draw_ms, ui_ms, triangles, level,
    /// picture, state, keys and the actions carried out (which the tests can replay).
    #[arg(long, value_name = "FILE")]
    pub frame_log: Option<PathBuf>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print what a model or volume file holds: counts, groups, components, edges, bounds, area,
    /// volume, data arrays, warnings (a volume: its grid, placement and labels).
    Info(InfoArgs),
    /// Write a model (or a volume's surfaces) as OBJ, STL, PLY or VTP, chosen by the output's
    /// extension; --fields adds computed point data (curvatures, radius, branch) to a VTP.
    Convert(ConvertArgs),
    /// Render a model to a PNG without a window: any shading mode, view and size.
    Render(RenderArgs),
    /// Smooth a model by subdivision (the original 6× scheme or Loop) and write it out.
    Subdivide(SubdivideArgs),
    /// Compute the vessel centrelines (both radii, branches, bifurcations) and write them as VTP.
    #[command(name = "centerline", alias = "centreline")]
    Centreline(CentrelineArgs),
    /// Split the surface into one group per vessel branch and write it (.vtp with BranchId, or .obj).
    Branches(BranchesArgs),
    /// The surface point under a pixel of the picture `vena render` makes with the same options.
    Pick(PickArgs),
    /// Distances between two points (straight and along the surface), the angle at a point
    /// between two others (--third), or the vessel's diameter at a point (--at).
    Measure(MeasureArgs),
    /// The distance from each vertex of one model to the other's surface and back (signed with
    /// --signed), its statistics and the Hausdorff distance, after a rigid alignment with
    /// --align icp; -o writes the first model with point data `Distance`.
    Compare(CompareArgs),
    /// The lumen's sections across the centrelines at steps along every branch (area,
    /// perimeter, diameters, ellipticity) and each branch's stenosis, as CSV, JSON or VTP.
    Sections(SectionsArgs),
    /// A vessel segmented from a CT or MR angiogram by region growing from seeds, written as its
    /// smoothed surface (and its centrelines with --centerlines).
    Segment(SegmentArgs),
    /// The case library: cases and their model files, notes, landmarks, Slicer markups; export,
    /// import and check.
    Case(CaseArgs),
}

#[derive(Debug, Args)]
pub struct PickArgs {
    /// The pixel, x,y from the picture's top-left corner (fractions allowed).
    #[arg(long, value_parser = parse_pixel)]
    pub pixel: [f32; 2],
    /// Print the hit as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub render: RenderArgs,
}

fn parse_pixel(s: &str) -> Result<[f32; 2], String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|x| x.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("'{s}' is not x,y"))?;
    match v[..] {
        [x, y] if x.is_finite() && y.is_finite() => Ok([x, y]),
        _ => Err(format!("'{s}' is not x,y")),
    }
}

#[derive(Debug, Args)]
pub struct MeasureArgs {
    pub file: PathBuf,
    /// The first point, x,y,z in the file's coordinates (snapped to the surface).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true, requires = "to")]
    pub from: Option<[f32; 3]>,
    /// The second point.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub to: Option<[f32; 3]>,
    /// The vessel's diameter at this point: the section across its centreline (computed first),
    /// or the section of least area through it where there is none.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true, conflicts_with_all = ["from", "to"])]
    pub at: Option<[f32; 3]>,
    /// A third point: the angle at --to between --from and --third.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true, requires = "from")]
    pub third: Option<[f32; 3]>,
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

#[derive(Debug, Args)]
pub struct SectionsArgs {
    /// The model, or several (one table, a row per section with its file).
    #[arg(required = true, num_args = 1..)]
    pub input: Vec<PathBuf>,
    /// Write the sections: .csv (a row per section, units in the column names), .json (with each
    /// branch's stenosis) or .vtp (each section a closed polyline, its values as cell data).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// The distance between sections along a branch, in model units (default: a fifth of the
    /// vessel's radius there).
    #[arg(long, value_name = "LENGTH")]
    pub step: Option<f32>,
    /// Print the sections and stenoses as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub ends: EndsArgs,
    #[command(flatten)]
    pub load: LoadArgs,
}

#[derive(Debug, Args)]
pub struct SegmentArgs {
    /// The volume: a DICOM folder, NIfTI, NRRD, MetaImage or VTI.
    pub input: PathBuf,
    /// A point inside the vessel, x,y,z in LPS mm (again for more: every seed grows in one run).
    #[arg(long, required = true, value_parser = parse_point64, allow_hyphen_values = true)]
    pub seed: Vec<[f64; 3]>,
    /// A point the region must not pass, x,y,z in LPS mm: a ball of --stop-radius (again for more).
    #[arg(long, value_parser = parse_point64, allow_hyphen_values = true)]
    pub stop: Vec<[f64; 3]>,
    /// The stoppers' radius, mm.
    #[arg(long, default_value_t = 2.0, value_parser = parse_positive64)]
    pub stop_radius: f64,
    /// The values that belong, LO,HI (default --auto: the seeds' mean ± --multiplier standard
    /// deviations, taken again over the region grown, as ITK's confidence-connected filter does).
    #[arg(long, value_name = "LO,HI", value_parser = parse_range, allow_hyphen_values = true, conflicts_with = "auto")]
    pub threshold: Option<[f32; 2]>,
    /// The range from the seeds' statistics (the default).
    #[arg(long)]
    pub auto: bool,
    /// How many standard deviations about the mean belong.
    #[arg(long, default_value_t = 2.5, value_parser = parse_positive)]
    pub multiplier: f32,
    /// The box the region stays in, x0,y0,z0,x1,y1,z1 in LPS mm.
    #[arg(long, value_name = "X0,Y0,Z0,X1,Y1,Z1", value_parser = parse_roi, allow_hyphen_values = true)]
    pub roi: Option<[f64; 6]>,
    /// The surface: .vtp, .stl, .obj or .ply.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Also the centrelines of the result, as .vtp.
    #[arg(long, value_name = "FILE")]
    pub centerlines: Option<PathBuf>,
    /// Surface smoothing passes after the mask's blur.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(0..=1000))]
    pub smooth: u32,
    /// A DICOM folder: the series (number or UID).
    #[arg(long, value_name = "N|UID")]
    pub series: Option<String>,
    /// Print what was found as JSON.
    #[arg(long)]
    pub json: bool,
}

fn parse_positive64(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("'{s}' is not a length above 0")),
    }
}

fn parse_roi(s: &str) -> Result<[f64; 6], String> {
    let v: Vec<f64> = s.split(',').filter_map(|x| x.trim().parse::<f64>().ok().filter(|x| x.is_finite())).collect();
    <[f64; 6]>::try_from(v).map_err(|_| format!("'{s}' is not a box: give x0,y0,z0,x1,y1,z1 in mm"))
}

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The model measured from: the distance of each of its vertices.
    pub a: PathBuf,
    /// The model measured to: the closest point of its surface (not of its vertices).
    pub b: PathBuf,
    /// Write the first model (moved, with --align icp) with its distances as point data
    /// `Distance`, VTK's name for it (a .vtp).
    #[arg(short, long, value_name = "FILE.vtp")]
    pub output: Option<PathBuf>,
    /// Write the second model with its distances to the first likewise.
    #[arg(long, value_name = "FILE.vtp")]
    pub output_b: Option<PathBuf>,
    /// Sign each distance by the other surface's outward side: negative inside it.
    #[arg(long)]
    pub signed: bool,
    /// Put the first model onto the second before measuring: `icp`, a rigid alignment by
    /// iterative closest points (reported as a 4×4 matrix), for models from two scans that are
    /// not in one space.
    #[arg(long, value_enum, default_value_t = Align::None)]
    pub align: Align,
    /// With --align icp, a uniform scale as well.
    #[arg(long)]
    pub scale: bool,
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Align {
    None,
    Icp,
}

#[derive(Debug, Args)]
pub struct CaseArgs {
    /// The library's directory (default: $VENA_LIBRARY, else the platform's data directory).
    #[arg(long, global = true)]
    pub library: Option<PathBuf>,
    #[command(subcommand)]
    pub command: CaseCommand,
}

#[derive(Debug, Subcommand)]
pub enum CaseCommand {
    /// Make a case of model files; prints its id.
    Add {
        #[arg(required = true)]
        files: Vec<PathBuf>,
        #[arg(long)]
        name: Option<String>,
        /// A field, KEY=VALUE (patient pseudonym, study date, tags…); repeat for more.
        #[arg(long = "field", value_parser = parse_key_value)]
        fields: Vec<(String, String)>,
        #[arg(long)]
        note: Option<String>,
        /// Leave the files where they are instead of copying them into the library.
        #[arg(long)]
        link: bool,
        #[arg(long)]
        json: bool,
    },
    /// The cases, newest change first; --search keeps those where every word starts a word of
    /// any field, note, name, file, landmark or comment.
    List {
        #[arg(long)]
        search: Option<String>,
        #[arg(long)]
        json: bool,
    },
    /// Everything about one case.
    Show {
        id: i64,
        #[arg(long)]
        json: bool,
    },
    /// Add a note to a case.
    Note { id: i64, text: String },
    /// Add a landmark (snapped to the case's model) to a case.
    Landmark {
        id: i64,
        /// The point, x,y,z in the model's units (kept as written with --no-snap).
        #[arg(long, value_parser = parse_point64, allow_hyphen_values = true)]
        at: [f64; 3],
        #[arg(long)]
        label: String,
        #[arg(long, default_value = "")]
        comment: String,
        /// Keep the point as given instead of moving it to the nearest surface point.
        #[arg(long)]
        no_snap: bool,
    },
    /// Add the points (and lines) of a 3D Slicer markups file (.mrk.json) to a case.
    Markups { id: i64, file: PathBuf },
    /// Remove a case (its stored files go when no other case uses them).
    Remove { id: i64 },
    /// Write a case into a new directory: case.json, models/, .mrk.json files.
    Export { id: i64, dir: PathBuf },
    /// Add a case from a directory `case export` wrote; prints its id.
    Import { dir: PathBuf },
    /// Check the database's integrity, every file's hash, unused stored files and partial
    /// copies left by interrupted adds.
    Check {
        /// Remove stored files no case uses and partial copies whose writer is gone, then check.
        #[arg(long)]
        clean: bool,
    },
}

fn parse_key_value(s: &str) -> Result<(String, String), String> {
    match s.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() => Ok((k.trim().to_owned(), v.to_owned())),
        _ => Err(format!("'{s}' is not KEY=VALUE")),
    }
}

/// Which ends to join; shared by `vena centerline` and `vena branches`.
#[derive(Debug, Args, Clone, Default)]
pub struct EndsArgs {
    /// The ends to join, as x,y,z;x,y,z;… in model units (default: every open end, else the caps
    /// or the tips of the vessel tree). Each snaps to the open end it lies in, or to the surface.
    #[arg(long, value_parser = parse_points, allow_hyphen_values = true)]
    pub ends: Option<Points>,
    /// A point at the inlet, x,y,z: the source is the end nearest it (default: the largest end).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub source: Option<[f32; 3]>,
    /// The most voxels the search grid may have (default 12000000, about 170 MB; 14 bytes each):
    /// raise it when a vessel is thin for the model's extent and the grid is refused as too coarse.
    #[arg(long, value_name = "N")]
    pub max_voxels: Option<usize>,
}

#[derive(Debug, Args)]
pub struct CentrelineArgs {
    /// The model, or several with --csv (one table for a study's batch).
    #[arg(required = true, num_args = 1..)]
    pub input: Vec<PathBuf>,
    /// Tables for statistics: one row per branch in FILE and one per bifurcation in FILE with
    /// `-bifurcations` before its extension, each with the file and its units.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// The centrelines as VTK XML PolyData (.vtp): one polyline per branch, point data
    /// MaximumInscribedSphereRadius, EquivalentRadius, Abscissas, BranchId; cell data BranchId.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub ends: EndsArgs,
    /// Print the ends, branches and bifurcations with their metrics as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

#[derive(Debug, Args)]
pub struct BranchesArgs {
    pub input: PathBuf,
    /// Output file: .vtp (cell data BranchId) or .obj (one `g` per branch).
    #[arg(short, long)]
    pub output: PathBuf,
    /// The branch and bifurcation tables too, as `vena centerline --csv` writes them.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    #[command(flatten)]
    pub ends: EndsArgs,
    #[command(flatten)]
    pub load: LoadArgs,
}

/// Points given on the command line.
#[derive(Debug, Clone)]
pub struct Points(pub Vec<[f32; 3]>);

fn parse_field(s: &str) -> Result<vena_anatomy::field::SurfaceField, String> {
    use vena_anatomy::field::SurfaceField;
    SurfaceField::parse(s).ok_or_else(|| {
        let names: Vec<&str> = SurfaceField::ALL.iter().map(|f| f.name()).collect();
        format!("expected one of {}", names.join(", "))
    })
}

fn parse_colour_map(s: &str) -> Result<vena_render::ColourMap, String> {
    use vena_render::ColourMap;
    ColourMap::parse(s).ok_or_else(|| {
        let names: Vec<&str> = ColourMap::ALL.iter().map(|m| m.name()).collect();
        format!("expected one of {}", names.join(", "))
    })
}

fn parse_range(s: &str) -> Result<[f32; 2], String> {
    match s.split_once(',').map(|(a, b)| (a.trim().parse::<f32>(), b.trim().parse::<f32>())) {
        Some((Ok(a), Ok(b))) if a.is_finite() && b.is_finite() && a != b => Ok([a, b]),
        _ => Err(format!("'{s}' is not MIN,MAX (two different numbers)")),
    }
}

fn parse_point(s: &str) -> Result<[f32; 3], String> {
    parse_xyz(s)
}

/// A point kept in double precision (a landmark given as 0.1 is stored as 0.1).
fn parse_point64(s: &str) -> Result<[f64; 3], String> {
    parse_xyz(s)
}

fn parse_xyz<T: std::str::FromStr + Into<f64> + Copy>(s: &str) -> Result<[T; 3], String> {
    let v: Vec<T> = s
        .split(',')
        .map(|c| c.trim().parse::<T>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("'{s}' is not x,y,z"))?;
    match v[..] {
        [x, y, z] if v.iter().all(|&c| c.into().is_finite()) => Ok([x, y, z]),
        _ => Err(format!("'{s}' is not x,y,z (three finite numbers)")),
    }
}

fn parse_points(s: &str) -> Result<Points, String> {
    s.split(';').filter(|p| !p.trim().is_empty()).map(parse_point).collect::<Result<Vec<_>, _>>().map(Points)
}

/// How to subdivide; shared by `vena subdivide` and `vena render --subdivide`.
#[derive(Debug, Args, Clone)]
pub struct SubdivisionArgs {
    /// original (the Catmull–Clark variant on triangles, 6× per level) or loop (4× per level).
    #[arg(long, default_value = "original", value_parser = parse_scheme)]
    pub scheme: vena_mesh::subdivide::Scheme,
    /// The original scheme's vertex rule: original (mean of the new edge points) or textbook (mean of
    /// the edge midpoints).
    #[arg(long, default_value = "original", value_parser = parse_rule)]
    pub rule: vena_mesh::subdivide::VertexRule,
    /// Keep the borders between groups sharp.
    #[arg(long)]
    pub crease_groups: bool,
}

#[derive(Debug, Args)]
pub struct SubdivideArgs {
    pub input: PathBuf,
    /// Output file: .obj, .stl, .ply or .vtp.
    #[arg(short, long)]
    pub output: PathBuf,
    /// How many times to subdivide.
    #[arg(long, default_value_t = 1)]
    pub levels: u32,
    #[command(flatten)]
    pub how: SubdivisionArgs,
    /// Write the text variant of STL or PLY (default: binary).
    #[arg(long)]
    pub ascii: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

fn parse_scheme(s: &str) -> Result<vena_mesh::subdivide::Scheme, String> {
    vena_mesh::subdivide::Scheme::parse(s).ok_or_else(|| "expected original or loop".to_owned())
}

fn parse_rule(s: &str) -> Result<vena_mesh::subdivide::VertexRule, String> {
    match s.to_ascii_lowercase().as_str() {
        "original" => Ok(vena_mesh::subdivide::VertexRule::Original),
        "textbook" => Ok(vena_mesh::subdivide::VertexRule::Textbook),
        _ => Err("expected original or textbook".to_owned()),
    }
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
    /// A segmentation volume (.nii, .nii.gz, .nrrd, .nhdr, .mha, .mhd, .vti): the surface of this
    /// label only (default: one surface per label).
    #[arg(long, value_name = "N")]
    pub label: Option<u32>,
    /// A volume: the surface of the voxels at or above this value (default for a grey-level
    /// image: halfway between its least and greatest value).
    #[arg(long, value_name = "X", allow_hyphen_values = true, value_parser = parse_level)]
    pub level: Option<f32>,
    /// A grey-level image: which side of the level is the object, `above` or `below` (default:
    /// the side that does not touch the image's border: below for a level set, negative inside).
    #[arg(long, value_name = "SIDE", value_parser = parse_inside)]
    pub inside: Option<vena_volume::Inside>,
    /// A volume: read its values as labels, one surface each (default: as the file and its values
    /// say, which `vena info` tells).
    #[arg(long, conflicts_with_all = ["grey", "level"])]
    pub labels: bool,
    /// A volume: read it as a grey-level image, one surface at --level.
    #[arg(long, conflicts_with = "label")]
    pub grey: bool,
    /// A volume: smoothing passes over its surfaces (0: the voxels' faces; at most 1000).
    #[arg(long, value_name = "ITERATIONS", default_value_t = vena_volume::surface::DEFAULT_SMOOTHING,
          value_parser = clap::value_parser!(u32).range(0..=1000))]
    pub smooth: u32,
    /// A volume: keep about this fraction of each surface's triangles (0 to 1).
    #[arg(long, value_name = "R", value_parser = parse_fraction)]
    pub decimate: Option<f32>,
    /// What the model's lengths are in, when its file does not say (STL, OBJ, PLY and VTK files
    /// never do): `mm`, or `unknown` (numbers then say "model units"). A volume's are mm.
    #[arg(long, value_name = "UNIT", value_parser = parse_units)]
    pub units: Option<vena_mesh::units::Units>,
    /// A DICOM folder: the series to read, by its number or SeriesInstanceUID (default: the
    /// largest volume series; `vena info DIR` lists them).
    #[arg(long, value_name = "N|UID")]
    pub series: Option<String>,
}

fn parse_units(s: &str) -> Result<vena_mesh::units::Units, String> {
    vena_mesh::units::Units::parse(s).ok_or_else(|| format!("'{s}' is not a unit this knows: mm or unknown"))
}

/// A level within single precision, where volumes keep their values: NaN, inf or 1e40 (which
/// float32 makes inf) would give a surface of nothing, or of everything.
fn parse_level(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x.abs() <= f64::from(f32::MAX) => Ok(x as f32),
        _ => Err(format!("'{s}' is not a level: give a finite number within ±3.4e38")),
    }
}

fn parse_inside(s: &str) -> Result<vena_volume::Inside, String> {
    match s.trim() {
        "above" => Ok(vena_volume::Inside::Above),
        "below" => Ok(vena_volume::Inside::Below),
        _ => Err(format!("'{s}' is not a side: above or below")),
    }
}

fn parse_fraction(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(r) if r > 0.0 && r <= 1.0 => Ok(r),
        _ => Err(format!("'{s}' is not a fraction: give a number above 0 and at most 1")),
    }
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
    /// Output file: .obj, .stl, .ply or .vtp.
    pub output: PathBuf,
    /// Fields to compute and write as point data (.vtp only), comma-separated: curvature-mean
    /// (Mean_Curvature), curvature-gaussian (Gauss_Curvature), radius (the distance to the vessel's
    /// centreline, Radius) and branch (BranchId), the last two from the centrelines.
    #[arg(long, value_parser = parse_field, value_delimiter = ',')]
    pub fields: Vec<vena_anatomy::field::SurfaceField>,
    /// Write the text variant of STL or PLY (default: binary).
    #[arg(long)]
    pub ascii: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The model or volume (any format `vena --help` lists); without one, the built-in sample.
    pub file: Option<PathBuf>,
    /// The PNG to write.
    #[arg(short, long, default_value = "vena.png")]
    pub output: PathBuf,
    /// Picture size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: [u32; 2],
    /// 0–5 or a name: gouraud, diffuse-vertex, diffuse, ambient, blinn-phong, phong; or flat.
    #[arg(long, default_value = "5", value_parser = parse_shading)]
    pub shading: vena_render::ShadingMode,
    /// front, back, left, right, top, bottom or iso.
    #[arg(long, default_value = "front", value_parser = parse_view)]
    pub view: vena_camera::StandardView,
    /// Degrees the camera moves right around the model from the view.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub azimuth: f32,
    /// Degrees the camera moves up around the model.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub elevation: f32,
    /// Degrees the picture turns clockwise.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub roll: f32,
    /// Orthographic instead of perspective projection.
    #[arg(long)]
    pub ortho: bool,
    /// Anti-aliasing: auto (4× MSAA on a GPU, FXAA on a software renderer), msaa4, fxaa or off.
    #[arg(long, value_enum, default_value_t = Aa::Auto)]
    pub aa: Aa,
    /// MSAA at this many samples per pixel (1: off), instead of --aa: another count the adapter
    /// supports, or it is refused with the list it does.
    #[arg(long, conflicts_with = "aa", value_parser = clap::value_parser!(u32).range(1..=64))]
    pub msaa: Option<u32>,
    /// Model colour, #rrggbb (sRGB).
    #[arg(long = "color", alias = "colour", value_parser = parse_colour)]
    pub colour: Option<vena_render::Srgb>,
    /// Background: #rrggbb, or #top,#bottom for a vertical gradient.
    #[arg(long, value_parser = parse_background)]
    pub background: Option<vena_render::Background>,
    /// Levels of detail: on draws the simplest level whose error is under half a pixel (built
    /// first, which costs more than it saves for one picture), off the model itself, auto (the
    /// default) on when --frames re-renders.
    #[arg(long, value_enum, default_value_t = Lod::Auto)]
    pub lod: Lod,
    /// Colour the surface by a value per vertex: an array of the file's, NAME[:COMPONENT|:magnitude]
    /// (`vena info` lists them), or a computed field: curvature-mean, curvature-gaussian, radius
    /// (the distance to the vessel's centreline) or branch; or `group`: each of the file's groups
    /// in its own colour.
    #[arg(long = "color-by", alias = "colour-by")]
    pub colour_by: Option<String>,
    /// Leave the legend (colour bar, name and range of `--color-by`) out of the picture.
    #[arg(long)]
    pub no_legend: bool,
    /// Where the groups that --color-by group, --hide-group, --group-color and --opacity name
    /// come from.
    #[arg(long, value_enum, default_value_t = Groups::File)]
    pub groups: Groups,
    /// Do not draw the group of this name (again for more; `vena info` lists the groups).
    #[arg(long, value_name = "NAME")]
    pub hide_group: Vec<String>,
    /// Draw the group of this name in this colour, NAME=#rrggbb (again for more).
    #[arg(long = "group-color", alias = "group-colour", value_name = "NAME=#RRGGBB", value_parser = parse_group_colour)]
    pub group_colour: Vec<(String, vena_render::Srgb)>,
    /// The model's opacity, A (0 to 1), or one group's, NAME=A (again for more): transparent
    /// surfaces are blended whatever their order.
    #[arg(long, value_name = "[NAME=]A")]
    pub opacity: Vec<String>,
    /// Cut the model along the plane through x,y,z with normal nx,ny,nz (model coordinates),
    /// keeping the side the normal points to; a closed model's cut is drawn filled.
    #[arg(long, value_name = "X,Y,Z,NX,NY,NZ", allow_hyphen_values = true, value_parser = parse_clip)]
    pub clip: Option<vena_render::ClipPlane>,
    /// The colour map: viridis, cividis, magma, inferno, plasma, turbo, coolwarm, greys or
    /// categorical (default: coolwarm for signed values, categorical for branches, else viridis).
    #[arg(long = "colormap", alias = "colour-map", value_parser = parse_colour_map)]
    pub colour_map: Option<vena_render::ColourMap>,
    /// The values at the colour map's ends, MIN,MAX (default: the 2nd and 98th percentiles).
    #[arg(long, value_parser = parse_range, allow_hyphen_values = true)]
    pub range: Option<[f32; 2]>,
    /// Draw the triangle edges over the surface.
    #[arg(long)]
    pub wireframe: bool,
    /// Use the adapter whose name contains this (see the error message for the list).
    #[arg(long)]
    pub adapter: Option<String>,
    /// Print how long each step took.
    #[arg(long)]
    pub timings: bool,
    /// Subdivide the model this many times before drawing it.
    #[arg(long, default_value_t = 0)]
    pub subdivide: u32,
    #[command(flatten)]
    pub how: SubdivisionArgs,
    /// After the picture, draw this many more frames and print the mean time per frame (the
    /// interactive budget: draw and wait for the GPU, no readback).
    #[arg(long, default_value_t = 0)]
    pub frames: u32,
    /// Stereo 3D: mono, left, right, row-interlaced, column-interlaced, checkerboard, anaglyph,
    /// anaglyph-dubois, side-by-side, side-by-side-half, top-bottom or top-bottom-half.
    #[arg(long, default_value = "mono", value_parser = parse_stereo)]
    pub stereo: vena_render::StereoMode,
    /// Distance between the eyes in model units; negative swaps them [default: a thirtieth of the
    /// convergence distance].
    #[arg(long, allow_negative_numbers = true, value_parser = parse_finite)]
    pub eye_separation: Option<f32>,
    /// Distance from the camera, in model units, of the plane that appears at the screen (no
    /// parallax) [default: the model's centre, the framing distance `vena info` prints].
    #[arg(long, allow_negative_numbers = true, value_parser = parse_positive)]
    pub convergence: Option<f32>,
    /// Give each eye the other's rows, columns, half or colours.
    #[arg(long)]
    pub swap_eyes: bool,
    /// Where the picture's top-left pixel would be on the screen, X,Y in pixels: the interlaced
    /// modes count rows and columns from the screen's corner.
    #[arg(long, default_value = "0,0", value_parser = parse_offset, allow_hyphen_values = true)]
    pub screen_offset: [i32; 2],
    /// A grey-level volume: a slice picture instead of the surface, axial, coronal or sagittal, at
    /// MM along its axis (LPS: S, P or L; default: the middle), fitted within --size.
    #[arg(long, value_name = "PLANE[:MM]", value_parser = parse_slice, allow_hyphen_values = true)]
    pub slice: Option<(vena_volume::slice::Plane, Option<f64>)>,
    /// The slice's window: WIDTH,LEVEL in the volume's units (HU for CT), or ct-angio,
    /// soft-tissue, bone or auto (default: ct-angio for a CT, else auto: the 1st to 99th
    /// percentile).
    #[arg(long, value_name = "W,L|PRESET", requires = "slice", allow_hyphen_values = true, value_parser = parse_window)]
    pub window: Option<Window>,
    #[command(flatten)]
    pub load: LoadArgs,
}

/// A slice's window, as given.
#[derive(Debug, Clone, Copy)]
pub enum Window {
    Preset(vena_volume::slice::Preset),
    Given(f32, f32),
}

fn parse_slice(s: &str) -> Result<(vena_volume::slice::Plane, Option<f64>), String> {
    let (plane, at) = s.split_once(':').map_or((s, None), |(p, a)| (p, Some(a)));
    let plane = vena_volume::slice::Plane::parse(plane)
        .ok_or_else(|| format!("'{plane}' is not a plane: axial, coronal or sagittal"))?;
    let at = match at {
        None => None,
        Some(a) => Some(
            a.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("'{a}' is not a position in mm"))?,
        ),
    };
    Ok((plane, at))
}

fn parse_window(s: &str) -> Result<Window, String> {
    use vena_volume::slice::Preset;
    let named = [
        ("ct-angio", Preset::CtAngio),
        ("soft-tissue", Preset::SoftTissue),
        ("bone", Preset::Bone),
        ("auto", Preset::Auto),
    ];
    if let Some((_, p)) = named.iter().find(|(n, _)| *n == s.trim()) {
        return Ok(Window::Preset(*p));
    }
    let parts: Vec<Option<f32>> =
        s.split(',').map(|v| v.trim().parse::<f32>().ok().filter(|x| x.is_finite())).collect();
    match parts[..] {
        [Some(w), Some(l)] if w > 0.0 => Ok(Window::Given(w, l)),
        _ => Err(format!("'{s}' is not a window: WIDTH,LEVEL (width above 0) or ct-angio, soft-tissue, bone, auto")),
    }
}

fn parse_stereo(s: &str) -> Result<vena_render::StereoMode, String> {
    vena_render::StereoMode::parse(s).ok_or_else(|| {
        let names: Vec<&str> = vena_render::StereoMode::ALL.iter().map(|m| m.name()).collect();
        format!("expected one of {}", names.join(", "))
    })
}

fn parse_finite(s: &str) -> Result<f32, String> {
    s.trim().parse::<f32>().ok().filter(|v| v.is_finite()).ok_or_else(|| format!("'{s}' is not a number"))
}

fn parse_positive(s: &str) -> Result<f32, String> {
    parse_finite(s).and_then(|v| if v > 0.0 { Ok(v) } else { Err(format!("{v} must be greater than 0")) })
}

fn parse_offset(s: &str) -> Result<[i32; 2], String> {
    let (x, y) = s.split_once(',').ok_or("expected X,Y in pixels, e.g. 0,1")?;
    match (x.trim().parse(), y.trim().parse()) {
        (Ok(x), Ok(y)) => Ok([x, y]),
        _ => Err(format!("'{s}' is not X,Y in whole pixels")),
    }
}

fn parse_size(s: &str) -> Result<[u32; 2], String> {
    let (w, h) = s.split_once(['x', 'X', '×']).ok_or("expected WIDTHxHEIGHT, e.g. 1920x1080")?;
    let n = |t: &str| t.trim().parse::<u32>().ok().filter(|v| (1..=16384).contains(v));
    match (n(w), n(h)) {
        (Some(w), Some(h)) => Ok([w, h]),
        _ => Err("width and height must be whole numbers from 1 to 16384".to_owned()),
    }
}

fn parse_shading(s: &str) -> Result<vena_render::ShadingMode, String> {
    vena_render::ShadingMode::parse(s)
        .ok_or_else(|| "expected 0-5, gouraud, diffuse-vertex, diffuse, ambient, blinn-phong, phong or flat".to_owned())
}

fn parse_view(s: &str) -> Result<vena_camera::StandardView, String> {
    vena_camera::StandardView::from_name(s)
        .ok_or_else(|| "expected front, back, left, right, top, bottom or iso".to_owned())
}

fn parse_colour(s: &str) -> Result<vena_render::Srgb, String> {
    vena_render::Srgb::parse(s).ok_or_else(|| format!("'{s}' is not a colour: expected #rrggbb"))
}

fn parse_group_colour(s: &str) -> Result<(String, vena_render::Srgb), String> {
    let (name, colour) = s.rsplit_once('=').ok_or_else(|| format!("'{s}' is not NAME=#rrggbb"))?;
    Ok((name.to_owned(), parse_colour(colour)?))
}

fn parse_clip(s: &str) -> Result<vena_render::ClipPlane, String> {
    vena_render::ClipPlane::parse(s)
}

fn parse_background(s: &str) -> Result<vena_render::Background, String> {
    match s.split_once(',') {
        Some((top, bottom)) => {
            Ok(vena_render::Background::Gradient { top: parse_colour(top)?, bottom: parse_colour(bottom)? })
        }
        None => Ok(vena_render::Background::Solid(parse_colour(s)?)),
    }
}

/// `--aa`'s choices, as the command line spells them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Aa {
    Auto,
    Msaa4,
    Fxaa,
    /// The mean of 8 pictures, each with its pixels moved by a fraction of a pixel (what the
    /// viewer at rest shows on a software renderer; 8 times the drawing).
    Accumulate,
    Off,
}

impl Aa {
    /// The renderer's anti-aliasing and sample count that `--aa` (or `--msaa`, when given) asks for.
    pub fn options(self, msaa: Option<u32>) -> (vena_render::AntiAliasing, u32) {
        use vena_render::AntiAliasing as A;
        match (msaa, self) {
            (Some(1), _) => (A::Off, 1),
            (Some(n), _) => (A::Msaa, n),
            (None, Aa::Auto) => (A::Auto, 4),
            (None, Aa::Msaa4) => (A::Msaa, 4),
            (None, Aa::Fxaa) => (A::Fxaa, 4),
            (None, Aa::Accumulate) => (A::Accumulate, 4),
            (None, Aa::Off) => (A::Off, 4),
        }
    }
}

/// `--groups`' choices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Groups {
    /// The file's own groups (OBJ groups, STL solids, the sample's vessels).
    File,
    /// The connected parts, largest first: "part 1", "part 2", ….
    Parts,
    /// The branches of the vessel's centrelines (computed first): "branch 0", "branch 1", ….
    Branches,
}

/// `--lod`'s choices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Lod {
    Auto,
    On,
    Off,
}
