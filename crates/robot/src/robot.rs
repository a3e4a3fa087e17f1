//! The loop: latest frame → [`Pipeline`] → motors (through the fail-safe) →
//! telemetry, the same for a camera, a recorded video and the simulator.
//!
//! Faults: a corrupt frame is skipped and counted; a timeout or an unplugged
//! camera stops the motors at once and the source reopens by itself (with
//! backoff) while the loop waits; SIGINT/SIGTERM (when the fail-safe handles
//! signals) stop the motors and end the run cleanly; a fatal source error or
//! a motor write error stops the motors and ends the run with an error.

use std::fmt;
use std::io;
use std::time::{Duration, Instant};

use homing_capture::{CaptureError, ErrorKind, FrameInfo, FrameSource};
use homing_core::{Command, FrameRef};
use homing_drive::{DriveError, FailSafe, Motors, Trip};

use crate::config::RobotConfig;
use crate::live::{Live, Stats};
use crate::notify::Notifier;
use crate::pipeline::{Outcome, Pipeline, PipelineError};
use crate::target::Shape;
use crate::telemetry::{Record, Status, Telemetry};

/// How a run goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Options {
    /// Stop after this many processed frames.
    pub frames: Option<u64>,
    /// Go on after arriving (motors stopped) until the frame limit.
    pub keep_running: bool,
    /// No status line on stderr each second.
    pub quiet: bool,
    /// Take frame times as frame number × this period instead of the
    /// source's clock (a file replayed as fast as it is read).
    pub period: Option<Duration>,
    /// Override every band's median size.
    pub median: Option<usize>,
    /// Override every band's minimum count, pixels.
    pub min_count: Option<u32>,
}

/// Why a run ended without an error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// The robot arrived at the object (motors stopped).
    Reached,
    /// The frame limit.
    FrameLimit,
    /// The source has no more frames.
    EndOfInput,
    /// A termination signal (its number).
    Signal(i32),
}

impl fmt::Display for End {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            End::Reached => f.write_str("reached the object"),
            End::FrameLimit => f.write_str("frame limit"),
            End::EndOfInput => f.write_str("end of input"),
            End::Signal(n) => write!(f, "{}", Trip::Signal(*n)),
        }
    }
}

/// What a run did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Summary {
    /// Frames processed.
    pub frames: u64,
    /// Frames with a detection.
    pub detections: u64,
    /// Frames the source dropped (stale or lost by the driver).
    pub dropped: u64,
    /// Corrupt frames skipped.
    pub skipped: u64,
    /// Times the source was unavailable (timeout, unplugged).
    pub faults: u64,
    /// The frame at which the robot arrived, if it did.
    pub reached_at: Option<u64>,
    /// Total processing time, µs.
    pub process_us: f64,
    /// Why the run ended (`None` while running).
    pub end: Option<End>,
}

impl Summary {
    /// Mean processing time per frame, µs.
    pub fn mean_process_us(&self) -> f64 {
        self.process_us / self.frames.max(1) as f64
    }
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} frames, {} with the object, {} dropped, {} corrupt skipped, {} faults, {}, \
             {:.0} µs mean processing",
            self.frames,
            self.detections,
            self.dropped,
            self.skipped,
            self.faults,
            match self.reached_at {
                Some(n) => format!("reached at frame {n}"),
                None => "not reached".into(),
            },
            self.mean_process_us()
        )?;
        if let Some(end) = self.end {
            write!(f, "; ended: {end}")?;
        }
        Ok(())
    }
}

/// Why a run failed; the motors are stopped.
#[derive(Debug)]
pub enum RunError {
    /// The source cannot go on.
    Capture(CaptureError),
    /// The motors failed, or the fail-safe tripped for a fault.
    Motors(DriveError),
    /// The pipeline could not be built for the frames.
    Pipeline(PipelineError),
    /// Writing telemetry failed.
    Telemetry(io::Error),
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Capture(e) => write!(f, "{e}"),
            RunError::Motors(e) => write!(f, "{e}"),
            RunError::Pipeline(e) => write!(f, "{e}"),
            RunError::Telemetry(e) => write!(f, "cannot write telemetry: {e}"),
        }
    }
}

impl std::error::Error for RunError {}

/// What one step of the loop did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step {
    /// A frame was processed.
    Frame(Outcome),
    /// No frame this time (corrupt, or the source is unavailable); go on.
    Waiting,
    /// The run is over.
    Done(End),
}

/// The robot: a frame source, the motors behind the fail-safe, the pipeline
/// and telemetry; generic over the source, and over the motors through the
/// fail-safe that wraps them.
pub struct Robot<S> {
    source: S,
    motors: FailSafe,
    config: RobotConfig,
    shape: Option<Shape>,
    pipeline: Option<Pipeline>,
    telemetry: Telemetry,
    options: Options,
    buf: Vec<u8>,
    summary: Summary,
    status: Status,
    last_status: Instant,
    notifier: Notifier,
    reached: bool,
    unavailable: bool,
    done: Option<End>,
    live: Option<Live>,
    rate: Rate,
}

/// Frames per second and mean processing time, over about a second at a time.
struct Rate {
    since: Instant,
    frames: u64,
    process_us: f64,
    /// The last second's (fps, mean µs).
    last: (f64, f64),
}

impl Rate {
    /// Counts a frame that took `process_us`; gives the last second's figures.
    fn tick(&mut self, process_us: f64) -> (f64, f64) {
        self.frames += 1;
        self.process_us += process_us;
        let seconds = self.since.elapsed().as_secs_f64();
        if seconds >= 1.0 || self.last.0 == 0.0 {
            self.last = (
                self.frames as f64 / seconds.max(1e-6),
                self.process_us / self.frames as f64,
            );
            if seconds >= 1.0 {
                (self.frames, self.process_us) = (0, 0.0);
                self.since = Instant::now();
            }
        }
        self.last
    }
}

impl<S: FrameSource> Robot<S> {
    /// A robot reading `source` and driving `motors` through a fail-safe
    /// with the deadman time `deadman`; `shape` is the target (`None`: the
    /// configured window).
    pub fn new<M: Motors + 'static>(
        source: S,
        motors: M,
        deadman: Duration,
        config: RobotConfig,
        shape: Option<Shape>,
        telemetry: Telemetry,
        options: Options,
    ) -> Result<Self, RunError> {
        let motors = FailSafe::new(Box::new(motors), deadman).map_err(RunError::Motors)?;
        Ok(Robot {
            source,
            motors,
            config,
            shape,
            pipeline: None,
            telemetry,
            options,
            buf: Vec::new(),
            summary: Summary::default(),
            status: Status::new(),
            last_status: Instant::now(),
            notifier: Notifier::from_env(),
            reached: false,
            unavailable: false,
            done: None,
            live: None,
            rate: Rate {
                since: Instant::now(),
                frames: 0,
                process_us: 0.0,
                last: (0.0, 0.0),
            },
        })
    }

    /// Shows every frame, its outcome and the loop's figures on `live`.
    pub fn serve(&mut self, live: Live) {
        self.live = Some(live);
    }

    /// The fail-safe, to install signal handling and the panic hook.
    pub fn fail_safe(&mut self) -> &mut FailSafe {
        &mut self.motors
    }

    /// The source.
    pub fn source(&self) -> &S {
        &self.source
    }

    /// The pipeline, once the first frame has been processed.
    pub fn pipeline(&self) -> Option<&Pipeline> {
        self.pipeline.as_ref()
    }

    /// The last frame, as the source wrote it.
    pub fn frame(&self) -> Option<FrameRef<'_>> {
        let (w, h) = self.pipeline.as_ref()?.frame();
        FrameRef::packed(self.buf.get(..w * h)?, w, h).ok()
    }

    /// What the run has done so far.
    pub fn summary(&self) -> &Summary {
        &self.summary
    }

    /// Telemetry records written so far.
    pub fn records(&self) -> u64 {
        self.telemetry.written()
    }

    /// Runs until the run ends; the motors are stopped when this returns.
    pub fn run(&mut self) -> Result<Summary, RunError> {
        self.notifier.ready();
        let result = loop {
            match self.step() {
                Ok(Step::Done(end)) => break Ok(end),
                Ok(_) => {}
                Err(e) => break Err(e),
            }
        };
        match result {
            Ok(end) => self.finish(end),
            Err(e) => {
                self.notifier.stopping();
                let _ = self.motors.apply(Command::Stop);
                let _ = self.telemetry.flush();
                Err(e)
            }
        }
    }

    /// Ends a run that [`Robot::step`] said is done: stops the motors,
    /// flushes the telemetry and gives the summary.
    pub fn finish(&mut self, end: End) -> Result<Summary, RunError> {
        self.done = Some(end);
        if let Some(live) = &self.live {
            live.end();
        }
        self.notifier.stopping();
        let _ = self.motors.apply(Command::Stop);
        self.telemetry.flush().map_err(RunError::Telemetry)?;
        self.summary.end = Some(end);
        Ok(self.summary)
    }

    /// One turn of the loop: one frame in, one command out.
    pub fn step(&mut self) -> Result<Step, RunError> {
        if let Some(end) = self.done {
            return Ok(Step::Done(end));
        }
        self.notifier.alive();
        if let Some(end) = self.stopped()? {
            return Ok(Step::Done(end));
        }
        if self
            .options
            .frames
            .is_some_and(|n| self.summary.frames >= n)
        {
            return Ok(Step::Done(End::FrameLimit));
        }
        let start = Instant::now();
        let captured = match self.source.next_frame(&mut self.buf) {
            Ok(captured) => captured,
            Err(e) => return self.capture_failed(e),
        };
        let info = captured.info;
        let capture_us = start.elapsed().as_secs_f64() * 1e6;
        if self.unavailable {
            self.unavailable = false;
            if !self.options.quiet {
                eprintln!("homing: frames again");
            }
        }
        let size = (info.width, info.height);
        let pipeline = match prepare(
            &mut self.pipeline,
            &self.config,
            self.shape.as_ref(),
            &self.options,
            size,
        ) {
            Ok(p) => p,
            Err(e) => {
                let e = RunError::Pipeline(e);
                self.motors.trip(Trip::Fault(e.to_string()));
                return Err(e);
            }
        };
        let t_ms = frame_time(self.options.period, &info);
        let started = Instant::now();
        let outcome = pipeline
            .process(&captured.frame, t_ms)
            .map_err(|e| RunError::Pipeline(PipelineError::Core(e)))?;
        let process_us = started.elapsed().as_secs_f64() * 1e6;
        let command = if self.reached {
            Command::Stop
        } else {
            outcome.decision.command
        };
        if let Err(e) = self.motors.apply(command) {
            return match self.stopped()? {
                Some(end) => Ok(Step::Done(end)),
                None => Err(RunError::Motors(e)),
            };
        }
        let frame = self.summary.frames;
        self.summary.frames += 1;
        self.summary.detections += u64::from(outcome.found.is_some());
        self.summary.dropped += info.dropped as u64;
        self.summary.process_us += process_us;
        self.telemetry
            .record(&Record {
                frame,
                t_ms,
                info: &info,
                outcome: &outcome,
                command,
                capture_us,
                process_us,
            })
            .map_err(RunError::Telemetry)?;
        if let Some(live) = &self.live {
            let (fps, process_us) = self.rate.tick(process_us);
            live.update(&Stats {
                frames: self.summary.frames,
                fps,
                process_us,
                median: outcome.median,
                command,
                status: outcome.status.name(),
                found: outcome.found.is_some(),
                dropped: self.summary.dropped,
                skipped: self.summary.skipped,
                faults: self.summary.faults,
                reached: self.reached || outcome.decision.reached,
                ended: false,
            });
            live.publish(&captured.frame, &outcome, command, pipeline.masks());
        }
        self.status.add(process_us);
        let since = self.last_status.elapsed();
        if !self.options.quiet && since >= Duration::from_secs(1) {
            self.status
                .print(since.as_secs_f64(), self.summary.frames, &outcome, command);
            self.last_status = Instant::now();
        }
        if outcome.decision.reached && !self.reached {
            self.reached = true;
            self.summary.reached_at = Some(frame);
            let _ = self.motors.apply(Command::Stop);
            if !self.options.keep_running {
                self.done = Some(End::Reached);
            }
        }
        Ok(Step::Frame(outcome))
    }

    /// A source error: skip, wait (motors stopped), end, or fail.
    fn capture_failed(&mut self, e: CaptureError) -> Result<Step, RunError> {
        match e.kind() {
            ErrorKind::Skip => {
                self.summary.skipped += 1;
                if !self.options.quiet {
                    eprintln!("homing: {e}; skipped");
                }
                Ok(Step::Waiting)
            }
            ErrorKind::Retry => {
                let _ = self.motors.apply(Command::Stop);
                self.summary.faults += 1;
                if !self.unavailable && !self.options.quiet {
                    eprintln!("homing: {e}; motors stopped until frames return");
                }
                self.unavailable = true;
                Ok(Step::Waiting)
            }
            ErrorKind::End => Ok(Step::Done(End::EndOfInput)),
            _ => Err(self.fault(RunError::Capture(e))),
        }
    }

    /// Stops the motors for good on a fault, and hands the error back.
    fn fault(&self, e: RunError) -> RunError {
        self.motors.trip(Trip::Fault(e.to_string()));
        e
    }

    /// How the run ends if the fail-safe has tripped: a signal ends it
    /// cleanly, anything else is an error.
    fn stopped(&self) -> Result<Option<End>, RunError> {
        match self.motors.tripped() {
            None => Ok(None),
            Some(Trip::Signal(n)) => Ok(Some(End::Signal(n))),
            Some(trip) => Err(RunError::Motors(DriveError::Stopped(trip))),
        }
    }
}

/// The frame's time in ms: the source's clock, or frame number × `period`.
fn frame_time(period: Option<Duration>, info: &FrameInfo) -> u64 {
    match period {
        Some(p) => ((p.as_nanos() * info.sequence as u128 + 500_000) / 1_000_000) as u64,
        None => info.timestamp.as_millis() as u64,
    }
}

/// The pipeline for `size` frames: `slot`'s, or a new one (the masks and
/// storage: allocation happens here, when the size changes, not per frame).
fn prepare<'p>(
    slot: &'p mut Option<Pipeline>,
    config: &RobotConfig,
    shape: Option<&Shape>,
    options: &Options,
    size: (usize, usize),
) -> Result<&'p mut Pipeline, PipelineError> {
    if let Some(p) = slot.take().filter(|p| p.frame() == size) {
        return Ok(slot.insert(p));
    }
    let p = Pipeline::new(config, shape, size)?
        .with_median(options.median)
        .with_min_count(options.min_count);
    Ok(slot.insert(p))
}
