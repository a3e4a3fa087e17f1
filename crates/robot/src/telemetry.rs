//! Telemetry: one JSON Lines record per processed frame, written without
//! allocating, and the one-line status a person watching reads each second.

use std::io::{self, BufWriter, Write};

use homing_capture::FrameInfo;
use homing_core::Command;

use crate::pipeline::Outcome;

/// One frame's record.
#[derive(Debug, Clone, Copy)]
pub struct Record<'a> {
    /// Frames processed before this one.
    pub frame: u64,
    /// The frame's time, ms.
    pub t_ms: u64,
    /// What the source said about it.
    pub info: &'a FrameInfo,
    /// What processing found and decided.
    pub outcome: &'a Outcome,
    /// The command written to the motors.
    pub command: Command,
    /// Time spent getting the frame, µs.
    pub capture_us: f64,
    /// Time spent processing it, µs.
    pub process_us: f64,
}

/// Where records go: nowhere, or a buffered writer.
pub struct Telemetry {
    out: Option<BufWriter<Box<dyn Write + Send>>>,
    written: u64,
}

/// A number, or `null` when there is none or it is not finite.
struct Num(Option<f64>);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            Some(v) if v.is_finite() => write!(f, "{:.2}", v),
            _ => f.write_str("null"),
        }
    }
}

/// An integer, or `null`.
struct Int(Option<u64>);

impl std::fmt::Display for Int {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            Some(v) => write!(f, "{v}"),
            None => f.write_str("null"),
        }
    }
}

impl Telemetry {
    /// No telemetry.
    pub fn none() -> Self {
        Telemetry {
            out: None,
            written: 0,
        }
    }

    /// Records to `out`, buffered (64 KiB).
    pub fn to(out: Box<dyn Write + Send>) -> Self {
        Telemetry {
            out: Some(BufWriter::with_capacity(64 * 1024, out)),
            written: 0,
        }
    }

    /// Records written so far.
    pub fn written(&self) -> u64 {
        self.written
    }

    /// Writes one record as a JSON line.
    pub fn record(&mut self, r: &Record<'_>) -> io::Result<()> {
        let Some(out) = &mut self.out else {
            return Ok(());
        };
        let o = r.outcome;
        let d = o.found.map(|f| f.detection);
        let w = d.map(|d| d.window);
        let confirmed = matches!(o.status, homing_core::Status::Confirmed);
        writeln!(
            out,
            "{{\"frame\":{},\"t_ms\":{},\"found\":{},\"confirmed\":{},\"status\":\"{}\",\
             \"x\":{},\"y\":{},\"width\":{},\"height\":{},\"angle\":{},\
             \"centroid_x\":{},\"centroid_y\":{},\"track_x\":{},\"track_y\":{},\"track_width\":{},\
             \"count\":{},\"k\":{},\"band\":{},\"bright\":{},\"command\":\"{}\",\"reached\":{},\
             \"dropped\":{},\"capture_us\":{:.1},\"process_us\":{:.1}}}",
            r.frame,
            r.t_ms,
            d.is_some(),
            confirmed,
            o.status.name(),
            Int(w.map(|w| w.x as u64)),
            Int(w.map(|w| w.y as u64)),
            Int(w.map(|w| w.width as u64)),
            Int(w.map(|w| w.height as u64)),
            Num(o.angle.map(f64::from)),
            Num(d.map(|d| d.centroid_x as f64)),
            Num(d.map(|d| d.centroid_y as f64)),
            Num(o.track.map(|t| t.x as f64)),
            Num(o.track.map(|t| t.y as f64)),
            Num(o.track.map(|t| t.width as f64)),
            Int(d.map(|d| d.count as u64)),
            o.median,
            o.band,
            o.bright,
            r.command.name(),
            o.decision.reached,
            r.info.dropped,
            r.capture_us,
            r.process_us,
        )?;
        self.written += 1;
        Ok(())
    }

    /// Writes out what is buffered.
    pub fn flush(&mut self) -> io::Result<()> {
        match &mut self.out {
            Some(out) => out.flush(),
            None => Ok(()),
        }
    }
}

/// The status line for stderr, at most once a second.
pub struct Status {
    frames: u64,
    process_us: f64,
}

impl Status {
    /// A fresh count.
    pub fn new() -> Self {
        Status {
            frames: 0,
            process_us: 0.0,
        }
    }

    /// Counts one processed frame.
    pub fn add(&mut self, process_us: f64) {
        self.frames += 1;
        self.process_us += process_us;
    }

    /// Writes the line for the last `seconds` and starts counting again.
    pub fn print(&mut self, seconds: f64, total: u64, o: &Outcome, command: Command) {
        let fps = self.frames as f64 / seconds.max(1e-9);
        let us = self.process_us / self.frames.max(1) as f64;
        let mut err = io::stderr().lock();
        let _ = match o.track {
            Some(t) => writeln!(
                err,
                "homing: frame {total}, {fps:.1} fps, {us:.0} µs/frame, k {}, {} at ({:.0}, {:.0}), {command}",
                o.median,
                o.status.name(),
                t.x,
                t.y
            ),
            None => writeln!(
                err,
                "homing: frame {total}, {fps:.1} fps, {us:.0} µs/frame, k {}, {}, {command}",
                o.median,
                o.status.name()
            ),
        };
        *self = Status::new();
    }
}

impl Default for Status {
    fn default() -> Self {
        Status::new()
    }
}
