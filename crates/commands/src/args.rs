//! Command-line arguments (clap derive).

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::net::SocketAddr;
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
    /// The robot: capture, detect, track and steer until the object is reached.
    Run(RunArgs),
    /// The robot in a simulated world (the default scenario unless one is named).
    Sim(SimArgs),
    /// Store what a camera (or any source) sees as a replayable .mjpeg file.
    Record(RecordArgs),
    /// Robot config files.
    #[command(subcommand)]
    Config(ConfigCommand),
}

/// `homing config ...`.
#[derive(Debug, Subcommand)]
pub enum ConfigCommand {
    /// Check a robot config file and print the values in effect.
    Check(ConfigCheckArgs),
}

/// `homing config check FILE`.
#[derive(Debug, Args)]
pub struct ConfigCheckArgs {
    /// The robot config file (TOML).
    pub file: PathBuf,
}

/// The detection settings `run` and `sim` take over the config file's.
#[derive(Debug, Args)]
pub struct TuneArgs {
    /// One median window side for every band (odd, 1 to 255).
    #[arg(long)]
    pub median: Option<usize>,
    /// A fixed bright threshold (0-255) instead of the automatic one.
    #[arg(long)]
    pub bright: Option<u8>,
    /// A box object window WIDTHxHEIGHT in pixels.
    #[arg(long, conflicts_with = "mask")]
    pub window: Option<String>,
    /// An object mask image: pixels >= 128 are the object's shape.
    #[arg(long)]
    pub mask: Option<PathBuf>,
    /// A fixed minimum count of bright pixels for every band.
    #[arg(long)]
    pub min_count: Option<u32>,
    /// Angles to try, degrees, comma-separated (--angles=-30,0,30); --angles=0 turns tilt off.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub angles: Option<Vec<i32>>,
}

/// What `run` and `sim` share: the config, telemetry and when to stop.
#[derive(Debug, Args)]
pub struct LoopArgs {
    /// Robot config file (TOML); for `sim`, its [camera] and [motors] are the simulator's own.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Write one JSON record per frame to this file (- for stdout).
    #[arg(long, value_name = "PATH")]
    pub telemetry: Option<PathBuf>,
    /// Stop after this many frames, 1 to 100 000 000 [sim: default the scenario's budget].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    pub frames: Option<u64>,
    /// Go on after reaching the object (motors stopped) until the frame limit.
    #[arg(long)]
    pub keep_running: bool,
    /// No status line on stderr each second.
    #[arg(long)]
    pub quiet: bool,
    /// Serve the live view on [ADDRESS:]PORT (address default 127.0.0.1; port 0: any free one).
    #[arg(long, value_name = "[ADDRESS:]PORT", value_parser = serve_address)]
    pub serve: Option<SocketAddr>,
    /// Most viewers of the live stream at once, 1 to 64.
    #[arg(long, default_value_t = 4, requires = "serve", value_parser = clap::value_parser!(u64).range(1..=64))]
    pub viewers: u64,
    #[command(flatten)]
    pub tune: TuneArgs,
}

/// `--serve`: a port alone is on 127.0.0.1; another address only when given,
/// as an IP address (`localhost` is 127.0.0.1). Names are not looked up:
/// that would link glibc's resolver into the static robot binary (+131 KB on
/// armv7) for a flag that wants an interface's address.
fn serve_address(s: &str) -> Result<SocketAddr, String> {
    if let Ok(port) = s.parse::<u16>() {
        return Ok(SocketAddr::from(([127, 0, 0, 1], port)));
    }
    let local = s
        .strip_prefix("localhost:")
        .map(|port| format!("127.0.0.1:{port}"));
    local.as_deref().unwrap_or(s).parse().map_err(|_| {
        format!(
            "{s:?} is not PORT or ADDRESS:PORT with an IP address \
             (e.g. 8080, or 0.0.0.0:8080 for every interface)"
        )
    })
}

/// `homing run`.
#[derive(Debug, Args)]
// A negative number after an option is its (bad) value, not an option.
#[command(allow_negative_numbers = true)]
pub struct RunArgs {
    /// A camera, a video (.avi, .mjpeg), an image file or a folder [default: [camera] device].
    #[arg(long)]
    pub source: Option<String>,
    /// Print the motor commands instead of driving the GPIO lines.
    #[arg(long)]
    pub dry_run: bool,
    #[command(flatten)]
    pub run: LoopArgs,
}

/// `homing sim`.
#[derive(Debug, Args)]
// A negative number after an option is its (bad) value, not an option.
#[command(allow_negative_numbers = true)]
pub struct SimArgs {
    /// A built-in scenario, a scenario file, or all (every built-in one).
    #[arg(long, default_value = "straight")]
    pub scenario: String,
    /// The noise seed [default: the scenario's].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Write every annotated camera frame and the top-down map (PNG) into DIR.
    #[arg(long, value_name = "DIR")]
    pub record: Option<PathBuf>,
    /// Print one JSON object per scenario.
    #[arg(long)]
    pub json: bool,
    /// With --serve: run as fast as the loop goes, not at the camera's frame rate.
    #[arg(long, requires = "serve")]
    pub fast: bool,
    #[command(flatten)]
    pub run: LoopArgs,
}

/// `homing record`.
#[derive(Debug, Args)]
// A negative number after an option is its (bad) value, not an option.
#[command(allow_negative_numbers = true)]
pub struct RecordArgs {
    /// A camera (/dev/video0 or its card name), any other source grab reads, or
    /// sim:SCENARIO (the simulated camera, the robot driving straight ahead).
    #[arg(long)]
    pub source: String,
    #[command(flatten)]
    pub camera: SourceArgs,
    /// The .mjpeg file to write (concatenated JPEGs, as `run --source` reads).
    #[arg(long)]
    pub out: PathBuf,
    /// Frames to store, 1 to 1 000 000.
    #[arg(long, default_value_t = 300, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub frames: u64,
}

/// `homing motors ...`.
#[derive(Debug, Subcommand)]
pub enum MotorsCommand {
    /// Drive each wheel forward and back for a moment, then stop, saying what it does.
    Test(MotorsTestArgs),
}

/// `homing motors test`.
#[derive(Debug, Args)]
// A negative number after an option is its (bad) value, not an option.
#[command(allow_negative_numbers = true)]
pub struct MotorsTestArgs {
    /// Robot config file (TOML) with a [motors] section.
    #[arg(long)]
    pub config: PathBuf,
    /// Log the commands instead of driving the GPIO lines.
    #[arg(long)]
    pub dry_run: bool,
    /// How long each step drives, in milliseconds (1 to 60 000).
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..=60_000))]
    pub step_ms: u64,
}

/// `homing filter IN OUT`.
#[derive(Debug, Args)]
// A negative number after an option is its (bad) value, not an option.
#[command(allow_negative_numbers = true)]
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
// A negative number after an option is its (bad) value, not an option.
#[command(allow_negative_numbers = true)]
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
    /// Also try the window or mask tilted at these angles, degrees, comma-separated
    /// (--angles=-30,0,30); the best angle is reported.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub angles: Option<Vec<i32>>,
    /// Print one JSON object per image instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write each image with the window, bounding box and centroid drawn into DIR.
    #[arg(long, value_name = "DIR")]
    pub annotate: Option<PathBuf>,
}

/// `homing bench`.
#[derive(Debug, Args)]
// A negative number after an option is its (bad) value, not an option.
#[command(allow_negative_numbers = true)]
pub struct BenchArgs {
    /// Frame width of the built-in scene, 41 to 4096.
    #[arg(long, default_value_t = 640, conflicts_with = "input", value_parser = side)]
    pub width: usize,
    /// Frame height of the built-in scene, 41 to 4096.
    #[arg(long, default_value_t = 480, conflicts_with = "input", value_parser = side)]
    pub height: usize,
    /// Time on this image instead of the built-in scene.
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Median window sides to time (repeatable).
    #[arg(long, default_values_t = [3, 5, 11])]
    pub median: Vec<usize>,
    /// Repetitions per stage, 1 to 100 000 (the median time is reported).
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub reps: u64,
    /// Print one JSON object per stage instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write the built-in scene to this image file, to time another tool on the same frame.
    #[arg(long, conflicts_with = "input")]
    pub save_scene: Option<PathBuf>,
    /// Only these stages, comma-separated: gray, negate, median, scan, detect,
    /// frame, search, track [default: all].
    #[arg(long, value_delimiter = ',', value_parser = ["gray", "negate", "median", "scan", "detect", "frame", "search", "track", "view"])]
    pub stage: Vec<String>,
}

/// `homing devices`.
#[derive(Debug, Args)]
pub struct DevicesArgs {
    /// Print one JSON object per device instead of text.
    #[arg(long)]
    pub json: bool,
}

/// What to ask a camera for, and how to read files.
#[derive(Debug, Args)]
pub struct SourceArgs {
    /// Camera frame width to ask for, 1 to 8192.
    #[arg(long, default_value_t = 640, value_parser = clap::value_parser!(u32).range(1..=8192))]
    pub width: u32,
    /// Camera frame height to ask for, 1 to 8192.
    #[arg(long, default_value_t = 480, value_parser = clap::value_parser!(u32).range(1..=8192))]
    pub height: u32,
    /// Camera frame rate to ask for, 1 to 1000.
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub fps: u32,
    /// Camera pixel formats to try, in order.
    #[arg(long, value_delimiter = ',', default_value = "GREY,YUYV,UYVY,MJPG")]
    pub format: Vec<String>,
    /// Longest wait for a camera frame, in milliseconds (1 to 60 000).
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..=60_000))]
    pub timeout_ms: u64,
    /// Start files and folders over at the end.
    #[arg(long = "loop")]
    pub looping: bool,
}

/// `homing grab`.
#[derive(Debug, Args)]
// A negative number after an option is its (bad) value, not an option.
#[command(allow_negative_numbers = true)]
pub struct GrabArgs {
    /// A camera (/dev/video0 or its card name), an image file, a folder of images,
    /// or a Motion-JPEG video (.avi, .mjpeg).
    pub source: String,
    #[command(flatten)]
    pub camera: SourceArgs,
    /// Frames to read, 1 to 100 000 000 (files and videos also stop at their end).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    pub frames: u64,
    /// Write each frame as DIR/frame-NNNNNN.pgm.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print one JSON object per frame instead of text.
    #[arg(long)]
    pub json: bool,
}

/// A side of the bench's built-in scene: 41 (the scan's window) to 4096
/// pixels, so its buffers stay well under a gigabyte.
fn side(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(v) if (41..=4096).contains(&v) => Ok(v),
        _ => Err(format!("{s} is not in 41..=4096")),
    }
}
