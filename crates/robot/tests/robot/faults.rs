//! The loop's faults, with a scripted frame source and recording or failing
//! motors: a corrupt frame is skipped and counted; a timeout stops the
//! motors at once and the robot goes on when frames return; a fatal source
//! error and a motor write error end the run with the motors stopped.

use std::collections::VecDeque;
use std::io;
use std::path::PathBuf;
use std::time::Duration;

use homing_capture::synthetic::Scene;
use homing_capture::{CaptureError, Captured, Corruption, FrameInfo, FrameSource};
use homing_core::{Command, FrameMut};
use homing_drive::{DriveError, Motors, Recorder};
use homing_robot::{End, Options, Robot, RobotConfig, RunError, Telemetry};

const W: usize = 320;
const H: usize = 240;

/// What the scripted source does next.
enum Next {
    /// A frame with the object at this column.
    Frame(f32),
    /// An error.
    Fail(CaptureError),
}

/// A source that plays a script, then ends.
struct Script {
    steps: VecDeque<Next>,
    sequence: u64,
}

impl Script {
    fn new(steps: Vec<Next>) -> Self {
        Script {
            steps: steps.into(),
            sequence: 0,
        }
    }
}

impl FrameSource for Script {
    fn next_frame<'b>(&mut self, buf: &'b mut Vec<u8>) -> Result<Captured<'b>, CaptureError> {
        match self.steps.pop_front() {
            None => Err(CaptureError::End),
            Some(Next::Fail(e)) => Err(e),
            Some(Next::Frame(x)) => {
                buf.resize(W * H, 0);
                let scene = Scene {
                    object_x: x,
                    object_y: 120.0,
                    radius: 16.0,
                    noise_percent: 2,
                    distractors: 0,
                    seed: self.sequence + 1,
                };
                scene.render(&mut FrameMut::packed(&mut buf[..], W, H).unwrap());
                let info = FrameInfo {
                    sequence: self.sequence,
                    timestamp: Duration::from_millis(33 * self.sequence),
                    dropped: 0,
                    width: W,
                    height: H,
                };
                self.sequence += 1;
                Ok(Captured::new(buf, info).unwrap())
            }
        }
    }
}

fn frames(n: usize) -> impl Iterator<Item = Next> {
    (0..n).map(|_| Next::Frame(160.0))
}

fn options() -> Options {
    Options {
        quiet: true,
        ..Options::default()
    }
}

fn timeout() -> CaptureError {
    CaptureError::Timeout {
        device: PathBuf::from("/dev/video-test"),
        waited: Duration::from_millis(1000),
    }
}

#[test]
fn a_corrupt_frame_is_skipped_and_a_timeout_stops_the_motors_until_frames_return() {
    let corrupt = CaptureError::Corrupt {
        path: PathBuf::from("/dev/video-test"),
        frame: None,
        cause: Corruption::Flagged,
    };
    let mut script: Vec<Next> = frames(10).collect();
    script.push(Next::Fail(corrupt));
    script.extend(frames(5));
    script.push(Next::Fail(timeout()));
    script.extend(frames(5));
    let (recorder, recording) = Recorder::new();
    let mut robot = Robot::new(
        Script::new(script),
        recorder,
        Duration::from_secs(10),
        RobotConfig::default(),
        None,
        Telemetry::none(),
        options(),
    )
    .unwrap();
    let summary = robot.run().unwrap();
    assert_eq!(summary.frames, 20);
    assert_eq!((summary.skipped, summary.faults), (1, 1));
    assert_eq!(summary.end, Some(End::EndOfInput));
    // The object dead ahead: the robot drove forward before the timeout,
    // wrote STOP at the timeout, and drove again after it.
    let commands: Vec<Command> = recording.entries().iter().map(|e| e.command).collect();
    let forward_at = |from: usize| {
        commands[from..]
            .iter()
            .position(|&c| c == Command::Forward)
            .map(|i| i + from)
    };
    let first = forward_at(0).expect("drove forward");
    let stop = commands[first..]
        .iter()
        .position(|&c| c == Command::Stop)
        .unwrap()
        + first;
    assert!(forward_at(stop).is_some(), "{commands:?}");
    assert_eq!(commands.last(), Some(&Command::Stop), "{commands:?}");
}

#[test]
fn a_fatal_source_error_ends_the_run_with_the_motors_stopped() {
    let mut script: Vec<Next> = frames(8).collect();
    script.push(Next::Fail(CaptureError::NotFound {
        path: PathBuf::from("gone.mjpeg"),
    }));
    let (recorder, recording) = Recorder::new();
    let mut robot = Robot::new(
        Script::new(script),
        recorder,
        Duration::from_secs(10),
        RobotConfig::default(),
        None,
        Telemetry::none(),
        options(),
    )
    .unwrap();
    let e = robot.run().unwrap_err();
    assert!(
        matches!(e, RunError::Capture(CaptureError::NotFound { .. })),
        "{e}"
    );
    assert!(e.to_string().contains("gone.mjpeg"), "{e}");
    assert_eq!(recording.last(), Some(Command::Stop));
    assert_eq!(robot.summary().frames, 8);
}

/// Motors whose lines fail after `ok` writes.
struct Failing {
    ok: std::sync::atomic::AtomicU32,
}

impl Motors for Failing {
    fn apply(&self, command: Command) -> Result<(), DriveError> {
        use std::sync::atomic::Ordering;
        if command == Command::Stop || self.ok.fetch_sub(1, Ordering::SeqCst) > 1 {
            return Ok(());
        }
        Err(DriveError::Write {
            device: PathBuf::from("/dev/gpiochip-test"),
            error: io::Error::from_raw_os_error(5),
        })
    }
}

#[test]
fn a_motor_write_error_ends_the_run() {
    let robot = Robot::new(
        Script::new(frames(30).collect()),
        Failing {
            ok: std::sync::atomic::AtomicU32::new(6),
        },
        Duration::from_secs(10),
        RobotConfig::default(),
        None,
        Telemetry::none(),
        options(),
    );
    let e = robot.unwrap().run().unwrap_err();
    assert!(matches!(e, RunError::Motors(_)), "{e}");
    assert!(e.to_string().contains("/dev/gpiochip-test"), "{e}");
}
