//! Steering: from where the object is to one drive [`Command`].
//!
//! [`Steer`] maps a [`Sighting`] (the tracked centroid column and apparent
//! width) to a command; [`Pilot`] adds what to do while there is no
//! confirmed track (stop, or spin to search) and says when the robot has
//! arrived. The object's horizontal offset from the frame centre picks the command:
//! inside the dead band the robot drives straight at it, inside the spin band
//! it turns (one wheel stops), beyond that it spins on the spot. When the
//! object's bounding box is as wide as the arrival width, the robot is close
//! enough and stops; with no object it stops too, so a lost target never
//! leaves the robot driving blind. Widths are in thousandths (‰) of the frame
//! width, so one setting fits every camera resolution.

use crate::track::{Status, Tracker};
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

/// Where the object is, as steering needs it: its centroid column and its
/// apparent width, both in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sighting {
    /// Centroid column (pixel centres at integers).
    pub x: f32,
    /// Apparent width (the bright pixels' bounding box), pixels.
    pub width: f32,
}

impl From<&Detection> for Sighting {
    fn from(d: &Detection) -> Self {
        Sighting {
            x: d.centroid_x,
            width: d.bbox.width as f32,
        }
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

    /// Whether an object `width` pixels wide in a frame `frame_width` wide is
    /// close enough (at least the arrival width).
    pub fn arrived(&self, width: f32, frame_width: usize) -> bool {
        width as f64 * 1000.0 >= self.arrive_width as f64 * frame_width as f64
    }

    /// The arrival width in ‰ of the frame width.
    pub fn arrive_width(&self) -> u16 {
        self.arrive_width
    }

    /// The command for `sighting` in a frame `frame_width` pixels wide; O(1).
    pub fn command(&self, sighting: Option<Sighting>, frame_width: usize) -> Command {
        let Some(s) = sighting else {
            return Command::Stop;
        };
        // Compared in f64, where these products are exact: twice the centroid's
        // distance from the frame centre, in pixels × 1000, against band ‰ × 2 × width.
        let width = frame_width as f64;
        if !s.width.is_finite() || self.arrived(s.width, frame_width) {
            return Command::Stop;
        }
        let offset = (2.0 * s.x as f64 - (width - 1.0)) * 1000.0;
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

/// What the robot does while no track is confirmed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Search {
    /// Stand still and wait for the object to come into view.
    Stop,
    /// Spin on the spot (towards the side the object was last seen on) for
    /// at most the search time, then stop.
    #[default]
    Spin,
}

/// The pilot's decision for one frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Decision {
    /// What the motors do.
    pub command: Command,
    /// The object is as wide as the arrival width: the robot has arrived.
    pub reached: bool,
}

/// From the tracker's state to a [`Decision`]: steer on the confirmed (or
/// coasting) track, stop while a new track is being confirmed, search while
/// there is none, stop on arrival.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pilot {
    /// The steering rule.
    pub steer: Steer,
    /// What to do without a track.
    pub search: Search,
    /// Longest spin without seeing the object, ms.
    pub search_ms: u32,
}

impl Pilot {
    /// The decision at time `t_ms` for a frame `frame_width` pixels wide; O(1).
    pub fn decide(&self, tracker: &Tracker, t_ms: u64, frame_width: usize) -> Decision {
        let drive = |command| Decision {
            command,
            reached: false,
        };
        match tracker.status() {
            Status::Confirmed | Status::Coasting => {
                let Some(e) = tracker.predict(t_ms) else {
                    return drive(Command::Stop);
                };
                if self.steer.arrived(e.width, frame_width) {
                    return Decision {
                        command: Command::Stop,
                        reached: true,
                    };
                }
                let sighting = Sighting {
                    x: e.x,
                    width: e.width,
                };
                drive(self.steer.command(Some(sighting), frame_width))
            }
            Status::Tentative => drive(Command::Stop),
            Status::Searching | Status::Lost => {
                let searching = t_ms.saturating_sub(tracker.lost_at_ms()) < self.search_ms as u64;
                if self.search == Search::Stop || !searching {
                    return drive(Command::Stop);
                }
                let left = tracker
                    .last_seen_x()
                    .is_none_or(|x| (x as f64) < (frame_width as f64 - 1.0) / 2.0);
                drive(if left {
                    Command::SpinLeft
                } else {
                    Command::SpinRight
                })
            }
        }
    }
}
