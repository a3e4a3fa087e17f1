//! Steering: from the frame's detection to one drive [`Command`].
//!
//! The object's horizontal offset from the frame centre picks the command:
//! inside the dead band the robot drives straight at it, inside the spin band
//! it turns (one wheel stops), beyond that it spins on the spot. When the
//! object's bounding box is as wide as the arrival width, the robot is close
//! enough and stops; with no object it stops too, so a lost target never
//! leaves the robot driving blind. Widths are in thousandths (‰) of the frame
//! width, so one setting fits every camera resolution.

use crate::{Detection, Error};

/// What the motors should do next.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Command {
    /// Both wheels stopped.
    #[default]
    Stop,
    /// Both wheels forward.
    Forward,
    /// Both wheels backward.
    Back,
    /// Left wheel stopped, right wheel forward: a forward curve to the left.
    TurnLeft,
    /// Left wheel forward, right wheel stopped: a forward curve to the right.
    TurnRight,
    /// Left wheel back, right wheel forward: rotate on the spot to the left.
    SpinLeft,
    /// Left wheel forward, right wheel back: rotate on the spot to the right.
    SpinRight,
}

impl Command {
    /// Every command, `Stop` first.
    pub const ALL: [Command; 7] = [
        Command::Stop,
        Command::Forward,
        Command::Back,
        Command::TurnLeft,
        Command::TurnRight,
        Command::SpinLeft,
        Command::SpinRight,
    ];

    /// Lower-case name, as in logs and config files (`"turn-left"`).
    pub const fn name(self) -> &'static str {
        match self {
            Command::Stop => "stop",
            Command::Forward => "forward",
            Command::Back => "back",
            Command::TurnLeft => "turn-left",
            Command::TurnRight => "turn-right",
            Command::SpinLeft => "spin-left",
            Command::SpinRight => "spin-right",
        }
    }
}

impl core::fmt::Display for Command {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// The steering rule's three widths, in ‰ of the frame width.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Steer {
    dead_band: u16,
    spin_band: u16,
    arrive_width: u16,
}

impl Default for Steer {
    /// Dead band ±100 ‰, spin beyond ±350 ‰, arrive at 500 ‰ wide.
    fn default() -> Self {
        Steer {
            dead_band: 100,
            spin_band: 350,
            arrive_width: 500,
        }
    }
}

impl Steer {
    /// A rule driving straight within ±`dead_band`, spinning beyond ±`spin_band`
    /// and stopping once the object is `arrive_width` wide (all ‰ of the frame
    /// width; needs `dead_band <= spin_band <= 500` and `1 <= arrive_width <= 1000`).
    pub const fn new(dead_band: u16, spin_band: u16, arrive_width: u16) -> Result<Self, Error> {
        if dead_band > spin_band || spin_band > 500 || arrive_width == 0 || arrive_width > 1000 {
            return Err(Error::BadSteering {
                dead_band,
                spin_band,
                arrive_width,
            });
        }
        Ok(Steer {
            dead_band,
            spin_band,
            arrive_width,
        })
    }

    /// The command for `detection` in a frame `frame_width` pixels wide; O(1).
    pub fn command(&self, detection: Option<&Detection>, frame_width: usize) -> Command {
        let Some(d) = detection else {
            return Command::Stop;
        };
        // Compared in f64, where these products are exact: twice the centroid's
        // distance from the frame centre, in pixels × 1000, against band ‰ × 2 × width.
        let width = frame_width as f64;
        if d.bbox.width as f64 * 1000.0 >= self.arrive_width as f64 * width {
            return Command::Stop;
        }
        let offset = (2.0 * d.centroid_x as f64 - (width - 1.0)) * 1000.0;
        if !offset.is_finite() {
            return Command::Stop;
        }
        let within = |band: u16| offset.abs() <= band as f64 * 2.0 * width;
        let (left, right) = if within(self.spin_band) {
            (Command::TurnLeft, Command::TurnRight)
        } else {
            (Command::SpinLeft, Command::SpinRight)
        };
        if within(self.dead_band) {
            Command::Forward
        } else if offset < 0.0 {
            left
        } else {
            right
        }
    }
}
