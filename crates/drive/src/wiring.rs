//! Which GPIO line drives which H-bridge input, and the table from a
//! [`Command`] to the level of every line.
//!
//! Each wheel has a `forward` and a `back` input (IN1/IN2 on an L298N or
//! TB6612) and optionally an `enable` input (ENA/PWMA). A wheel turns forward
//! with `forward` active and `back` inactive, backward the other way round, and
//! is stopped with both inactive and `enable` inactive. So STOP is every line
//! inactive, which is what pull-down resistors give when the lines are
//! released. `active_low` flips a line's physical level.

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::Deserialize;

use crate::Command;

/// One GPIO line: its offset on the chip and its polarity. In a config file
/// `17` or `{ offset = 17, active_low = true }`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Line {
    /// Line offset on the chip (0-based).
    pub offset: u32,
    /// The input is active at 0 V (physical low) instead of high.
    pub active_low: bool,
}

/// What a line may be written as, for error messages.
const LINE: &str = "a line: an offset from 0 to 4294967295, or { offset = N, active_low = true }";

impl<'de> Deserialize<'de> for Line {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Line;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(LINE)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Line, E> {
                u32::try_from(v)
                    .map(Line::high)
                    .map_err(|_| E::custom(format_args!("{v} is not {LINE}")))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Line, E> {
                self.visit_i64(i64::try_from(v).unwrap_or(-1))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Line, A::Error> {
                let (mut offset, mut active_low) = (None, false);
                while let Some(key) = map.next_key::<String>()? {
                    match key.as_str() {
                        "offset" => offset = Some(map.next_value::<Line>()?.offset),
                        "active_low" => active_low = map.next_value()?,
                        other => {
                            return Err(de::Error::custom(format_args!(
                                "unknown field `{other}` in {LINE}"
                            )))
                        }
                    }
                }
                let offset =
                    offset.ok_or_else(|| de::Error::custom(format_args!("no offset: {LINE}")))?;
                Ok(Line { offset, active_low })
            }
        }
        d.deserialize_any(V)
    }
}

impl Line {
    /// An active-high line at `offset`.
    pub const fn high(offset: u32) -> Self {
        Line {
            offset,
            active_low: false,
        }
    }

    /// The physical level (0 or 1) that makes this line `active` or not.
    pub const fn level(self, active: bool) -> u8 {
        (active != self.active_low) as u8
    }
}

/// The inputs of one wheel's half of the H-bridge.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelLines {
    /// Active turns the wheel forward.
    pub forward: Line,
    /// Active turns the wheel backward.
    pub back: Line,
    /// Active powers the wheel (on/off only: no speed control).
    pub enable: Option<Line>,
}

/// What one wheel does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wheel {
    /// Not driven (coasting).
    Stopped,
    /// Turning forward.
    Forward,
    /// Turning backward.
    Back,
}

impl Wheel {
    /// Lower-case name for logs.
    pub const fn name(self) -> &'static str {
        match self {
            Wheel::Stopped => "stopped",
            Wheel::Forward => "forward",
            Wheel::Back => "back",
        }
    }
}

/// Left and right wheel for `command`.
pub const fn wheels(command: Command) -> (Wheel, Wheel) {
    use Wheel::*;
    match command {
        Command::Stop => (Stopped, Stopped),
        Command::Forward => (Forward, Forward),
        Command::Back => (Back, Back),
        Command::TurnLeft => (Stopped, Forward),
        Command::TurnRight => (Forward, Stopped),
        Command::SpinLeft => (Back, Forward),
        Command::SpinRight => (Forward, Back),
    }
}

/// The most lines a wiring uses: two wheels × (forward, back, enable).
pub const MAX_LINES: usize = 6;

/// Physical levels (0 or 1) of a wiring's lines, in [`Wiring::lines`] order; no allocation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Levels {
    values: [u8; MAX_LINES],
    len: usize,
}

impl Levels {
    /// The levels as a slice, one per line.
    pub fn as_slice(&self) -> &[u8] {
        &self.values[..self.len]
    }
}

/// Both wheels' lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wiring {
    /// The left wheel.
    pub left: WheelLines,
    /// The right wheel.
    pub right: WheelLines,
}

impl Wiring {
    /// Every line, in the order [`Wiring::levels`] reports them: left forward,
    /// left back, left enable (if any), then the same for the right wheel.
    pub fn lines(&self) -> impl Iterator<Item = Line> + '_ {
        [&self.left, &self.right]
            .into_iter()
            .flat_map(|w| [Some(w.forward), Some(w.back), w.enable])
            .flatten()
    }

    /// The first line offset used twice, if any.
    pub fn duplicate(&self) -> Option<u32> {
        let offsets: Vec<u32> = self.lines().map(|l| l.offset).collect();
        offsets
            .iter()
            .enumerate()
            .find(|(i, o)| offsets[..*i].contains(o))
            .map(|(_, o)| *o)
    }

    /// The physical level of every line for `command`; O(lines), no allocation.
    pub fn levels(&self, command: Command) -> Levels {
        let (left, right) = wheels(command);
        let mut out = Levels {
            values: [0; MAX_LINES],
            len: 0,
        };
        for (lines, wheel) in [(&self.left, left), (&self.right, right)] {
            let mut push = |line: Line, active: bool| {
                out.values[out.len] = line.level(active);
                out.len += 1;
            };
            push(lines.forward, wheel == Wheel::Forward);
            push(lines.back, wheel == Wheel::Back);
            if let Some(enable) = lines.enable {
                push(enable, wheel != Wheel::Stopped);
            }
        }
        out
    }
}
