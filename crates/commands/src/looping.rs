//! What `run` and `sim` share: their config, telemetry and options from the flags.

use std::io::Write;
use std::path::Path;

use homing_robot::{Live, Options, RobotConfig, Telemetry};

use crate::args::LoopArgs;
use crate::config;
use crate::error::CliError;

/// The config file with the TUNE flags applied, and the loop's options
/// (`quiet` also when the caller has its own output).
pub fn setup(l: &LoopArgs, quiet: bool) -> Result<(RobotConfig, Options), CliError> {
    let config = config::load(l.config.as_deref(), &l.tune)?;
    let options = Options {
        frames: l.frames,
        keep_running: l.keep_running,
        quiet: l.quiet || quiet,
        period: None,
        median: l.tune.median,
        min_count: l.tune.min_count,
    };
    Ok((config, options))
}

/// Where `--telemetry` writes: nowhere, a file, or stdout for `-`.
pub fn telemetry(l: &LoopArgs) -> Result<Telemetry, CliError> {
    let Some(path) = &l.telemetry else {
        return Ok(Telemetry::none());
    };
    let out: Box<dyn Write + Send> = if path == Path::new("-") {
        Box::new(std::io::stdout())
    } else {
        Box::new(std::fs::File::create(path).map_err(|e| {
            CliError::Runtime(format!("{}: cannot write telemetry: {e}", path.display()))
        })?)
    };
    Ok(Telemetry::to(out))
}

/// The live view `--serve` asks for, listening; its address goes to stderr.
pub fn live(l: &LoopArgs) -> Result<Option<Live>, CliError> {
    let Some(address) = l.serve else {
        return Ok(None);
    };
    let live = Live::serve(address, l.viewers as usize)
        .map_err(|e| CliError::Runtime(format!("--serve: {e}")))?;
    eprintln!("homing: live view at http://{}/", live.address());
    Ok(Some(live))
}
