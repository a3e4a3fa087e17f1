//! `homing run`: the robot loop on a camera, or replaying a video, image
//! folder or .mjpeg recording frame by frame.

use std::time::Duration;

use homing_drive::failsafe::DEFAULT_DEADMAN;
use homing_drive::{DryRun, Motors};
use homing_robot::target::Shape;
use homing_robot::{Options, Robot};

use crate::args::RunArgs;
use crate::error::CliError;
use crate::{looping, source};

/// Runs the loop until the object is reached, the input ends, the frame
/// limit, or a signal; the motors are stopped on every way out.
pub fn run(a: &RunArgs) -> Result<(), CliError> {
    let (config, options) = looping::setup(&a.run, false)?;
    let shape = match &config.target.mask {
        Some(path) => Some(Shape::load(path).map_err(CliError::from)?),
        None => None,
    };
    let spec = a
        .source
        .clone()
        .unwrap_or_else(|| config.camera.device.clone());
    let camera = config.camera_config()?;
    let source = source::open(&spec, &camera, false)?;
    let live = source.camera().is_some();
    let motors: Box<dyn Motors> = match &config.motors {
        Some(m) if !a.dry_run => m
            .open(false, Box::new(std::io::stderr()))
            .map_err(|e| CliError::Runtime(e.to_string()))?,
        // The dry run's log is the run's output: stdout, unless telemetry is.
        _ if a.run.telemetry.as_deref() == Some(std::path::Path::new("-")) => {
            Box::new(DryRun::new(Box::new(std::io::stderr())))
        }
        _ => Box::new(DryRun::new(Box::new(std::io::stdout()))),
    };
    let deadman = config
        .motors
        .as_ref()
        .map_or(DEFAULT_DEADMAN, |m| m.deadman());
    let telemetry = looping::telemetry(&a.run)?;
    let view = looping::live(&a.run)?;
    let options = Options {
        // A file is replayed at the camera's nominal rate, whatever its pace.
        period: (!live).then(|| Duration::from_secs_f64(1.0 / config.camera.fps as f64)),
        ..options
    };
    let mut robot = Robot::new(source, motors, deadman, config, shape, telemetry, options)
        .map_err(|e| CliError::Runtime(e.to_string()))?;
    robot
        .fail_safe()
        .handle_signals()
        .map_err(|e| CliError::Runtime(e.to_string()))?;
    robot.fail_safe().install_panic_hook();
    if let Some(view) = view {
        robot.serve(view);
    }
    let summary = robot.run().map_err(|e| CliError::Runtime(e.to_string()))?;
    eprintln!("homing run: {summary}");
    Ok(())
}
