//! Command-line arguments (clap derive).

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Real-time object tracker for small robots: find a dark object and steer to it.
#[derive(Debug, Parser)]
#[command(name = "homing", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Median-filter (and optionally negate) an image file.
    Filter(FilterArgs),
    /// Find the object in image files.
    Detect(DetectArgs),
    /// Time each pipeline stage on this machine.
    Bench(BenchArgs),
    /// List the V4L2 cameras with their formats, sizes and frame rates.
    Devices(DevicesArgs),
    /// Read frames from a camera, an image file or folder, or an MJPEG video.
    Grab(GrabArgs),
    /// Motor commands: a bench test with the wheels off the ground.
    #[command(subcommand)]
    Motors(MotorsCommand),
}

/// `homing motors ...`.
#[derive(Debug, Subcommand)]
pub enum MotorsCommand {
    /// Drive each wheel forward and back for a moment, then stop, saying what it does.
    Test(MotorsTestArgs),
}

/// `homing motors test`.
#[derive(Debug, Args)]
pub struct MotorsTestArgs {
    /// Robot config file (TOML) with a [motors] section.
    #[arg(long)]
    pub config: PathBuf,
    /// Log the commands instead of driving the GPIO lines.
    #[arg(long)]
    pub dry_run: bool,
    /// How long each step drives, in milliseconds.
    #[arg(long, default_value_t = 1000)]
    pub step_ms: u64,
}

/// `homing filter IN OUT`.
#[derive(Debug, Args)]
pub struct FilterArgs {
    /// Input image (PNG, JPEG, PGM/PPM, BMP).
    pub input: PathBuf,
    /// Output image; the format follows the extension.
    pub output: PathBuf,
    /// Median window side, odd, 1 to 255.
    #[arg(long, default_value_t = 5)]
    pub median: usize,
    /// Write 255 - x after filtering.
    #[arg(long)]
    pub negate: bool,
}

/// Which window position `detect` reports.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum ModeArg {
    /// The first position in raster order whose count exceeds --min-count.
    First,
    /// The position with the highest count.
    Best,
}

/// `homing detect IMAGE...`.
#[derive(Debug, Args)]
pub struct DetectArgs {
    /// Images to search.
    #[arg(required = true)]
    pub images: Vec<PathBuf>,
    /// Median window side, odd, 1 to 255.
    #[arg(long, default_value_t = 5)]
    pub median: usize,
    /// Object window as WIDTHxHEIGHT in pixels.
    #[arg(long, default_value = "41x41", conflicts_with = "mask")]
    pub window: String,
    /// Object mask image: pixels >= 128 are the object's shape.
    #[arg(long)]
    pub mask: Option<PathBuf>,
    /// A negated filtered pixel at or above this counts as object (0-255).
    #[arg(long, default_value_t = 160)]
    pub bright: u8,
    /// Report the object only above this many bright pixels [default: half the window area].
    #[arg(long)]
    pub min_count: Option<u32>,
    /// Which window position to report.
    #[arg(long, value_enum, default_value_t = ModeArg::Best)]
    pub mode: ModeArg,
    /// Print one JSON object per image instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write each image with the window, bounding box and centroid drawn into DIR.
    #[arg(long, value_name = "DIR")]
    pub annotate: Option<PathBuf>,
}

/// `homing bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Frame width of the built-in scene.
    #[arg(long, default_value_t = 640, conflicts_with = "input")]
    pub width: usize,
    /// Frame height of the built-in scene.
    #[arg(long, default_value_t = 480, conflicts_with = "input")]
    pub height: usize,
    /// Time on this image instead of the built-in scene.
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Median window sides to time (repeatable).
    #[arg(long, default_values_t = [3, 5, 11])]
    pub median: Vec<usize>,
    /// Repetitions per stage (the median time is reported).
    #[arg(long, default_value_t = 30)]
    pub reps: usize,
    /// Print one JSON object per stage instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write the built-in scene to this image file, to time another tool on the same frame.
    #[arg(long, conflicts_with = "input")]
    pub save_scene: Option<PathBuf>,
}

/// `homing devices`.
#[derive(Debug, Args)]
pub struct DevicesArgs {
    /// Print one JSON object per device instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Where frames come from and what to ask a camera for.
#[derive(Debug, Args)]
pub struct SourceArgs {
    /// A camera (/dev/video0 or its card name), an image file, a folder of images,
    /// or a Motion-JPEG video (.avi, .mjpeg).
    pub source: String,
    /// Camera frame width to ask for.
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    /// Camera frame height to ask for.
    #[arg(long, default_value_t = 480)]
    pub height: u32,
    /// Camera frame rate to ask for.
    #[arg(long, default_value_t = 30)]
    pub fps: u32,
    /// Camera pixel formats to try, in order.
    #[arg(long, value_delimiter = ',', default_value = "GREY,YUYV,UYVY,MJPG")]
    pub format: Vec<String>,
    /// Longest wait for a camera frame, in milliseconds.
    #[arg(long, default_value_t = 1000)]
    pub timeout_ms: u64,
    /// Start files and folders over at the end.
    #[arg(long = "loop")]
    pub looping: bool,
}

/// `homing grab`.
#[derive(Debug, Args)]
pub struct GrabArgs {
    #[command(flatten)]
    pub source: SourceArgs,
    /// Frames to read (files and videos also stop at their end).
    #[arg(long, default_value_t = 10)]
    pub frames: u64,
    /// Write each frame as DIR/frame-NNNNNN.pgm.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print one JSON object per frame instead of text.
    #[arg(long)]
    pub json: bool,
}
