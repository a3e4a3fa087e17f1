//! `homing motors test`: each wheel forward and back for a moment, then STOP,
//! through the same fail-safe the robot loop uses.

use std::io::Write;
use std::time::{Duration, Instant};

use homing_drive::wiring::wheels;
use homing_drive::{Command, DriveError, FailSafe, Trip};

use crate::args::MotorsTestArgs;
use crate::error::CliError;
use homing_robot::RobotConfig;

/// The test's steps: every wheel in each direction, alone and together.
const STEPS: [Command; 6] = [
    Command::TurnRight,
    Command::TurnLeft,
    Command::SpinLeft,
    Command::SpinRight,
    Command::Forward,
    Command::Back,
];

/// Runs the bench test; a signal stops it cleanly (exit 0), a fault is an error.
pub fn test(args: &MotorsTestArgs) -> Result<(), CliError> {
    let config = RobotConfig::load(&args.config)?;
    let Some(motors) = &config.motors else {
        return Err(CliError::Usage(format!(
            "{}: has no [motors] section to test",
            args.config.display()
        )));
    };
    let deadman = motors.deadman();
    let motors = motors
        .open(args.dry_run, Box::new(std::io::stdout()))
        .map_err(|e| CliError::Runtime(e.to_string()))?;
    let mut fail_safe =
        FailSafe::new(motors, deadman).map_err(|e| CliError::Runtime(e.to_string()))?;
    fail_safe
        .handle_signals()
        .map_err(|e| CliError::Runtime(e.to_string()))?;
    fail_safe.install_panic_hook();

    let step = Duration::from_millis(args.step_ms);
    say!(
        "motors test: {} steps of {} ms, deadman {} ms; wheels off the ground, Ctrl-C stops",
        STEPS.len(),
        args.step_ms,
        fail_safe.deadman().as_millis()
    );
    for command in STEPS {
        let (left, right) = wheels(command);
        say!(
            "{command}: left wheel {}, right wheel {}",
            left.name(),
            right.name()
        );
        let _ = std::io::stdout().flush();
        if !hold(&fail_safe, command, step)? || !hold(&fail_safe, Command::Stop, step / 2)? {
            return Ok(());
        }
    }
    say!("motors test: done, motors stopped");
    Ok(())
}

/// Repeats `command` for `time`, feeding the deadman; false when a signal stopped the motors.
fn hold(fail_safe: &FailSafe, command: Command, time: Duration) -> Result<bool, CliError> {
    let start = Instant::now();
    // Three commands per deadman period keep it fed even on a slow board.
    let period = (fail_safe.deadman() / 3).min(Duration::from_millis(50));
    loop {
        match fail_safe.apply(command) {
            Ok(()) => {}
            Err(DriveError::Stopped(trip)) => {
                say!("motors stopped: {trip}");
                return match trip {
                    Trip::Signal(_) => Ok(false),
                    _ => Err(CliError::Runtime(format!("motors stopped: {trip}"))),
                };
            }
            Err(e) => return Err(CliError::Runtime(e.to_string())),
        }
        if start.elapsed() >= time {
            return Ok(true);
        }
        std::thread::sleep(period.min(time.saturating_sub(start.elapsed())));
    }
}
