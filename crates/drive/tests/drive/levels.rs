//! The command → line-level table, for every command and every active-low combination.

use homing_drive::wiring::{WheelLines, Wiring};
use homing_drive::{Command, Line};

/// Active (logical) levels per command, written out by hand from the H-bridge
/// truth table: left forward, left back, left enable, right forward, right back, right enable.
const TABLE: [(Command, [u8; 6]); 7] = [
    (Command::Stop, [0, 0, 0, 0, 0, 0]),
    (Command::Forward, [1, 0, 1, 1, 0, 1]),
    (Command::Back, [0, 1, 1, 0, 1, 1]),
    (Command::TurnLeft, [0, 0, 0, 1, 0, 1]),
    (Command::TurnRight, [1, 0, 1, 0, 0, 0]),
    (Command::SpinLeft, [0, 1, 1, 1, 0, 1]),
    (Command::SpinRight, [1, 0, 1, 0, 1, 1]),
];

fn wiring(active_low: u8, enable: bool) -> Wiring {
    let line = |i: u32| Line {
        offset: 10 + i,
        active_low: active_low & (1 << i) != 0,
    };
    Wiring {
        left: WheelLines {
            forward: line(0),
            back: line(1),
            enable: enable.then(|| line(2)),
        },
        right: WheelLines {
            forward: line(3),
            back: line(4),
            enable: enable.then(|| line(5)),
        },
    }
}

#[test]
fn every_command_and_polarity_gives_the_table() {
    assert_eq!(TABLE.map(|(c, _)| c), Command::ALL);
    for active_low in 0u8..64 {
        for enable in [true, false] {
            let w = wiring(active_low, enable);
            for (command, active) in TABLE {
                let want: Vec<u8> = (0..6)
                    .filter(|i| enable || (i % 3 != 2))
                    .map(|i| active[i] ^ ((active_low >> i) & 1))
                    .collect();
                assert_eq!(
                    w.levels(command).as_slice(),
                    &want[..],
                    "{command}, active-low mask {active_low:06b}, enable {enable}"
                );
                let offsets: Vec<u32> = w.lines().map(|l| l.offset).collect();
                assert_eq!(offsets.len(), want.len());
            }
        }
    }
}

#[test]
fn stop_is_every_line_inactive() {
    // What pull-downs give a released active-high line: STOP.
    let w = wiring(0, true);
    assert_eq!(w.levels(Command::Stop).as_slice(), &[0; 6]);
    let w = wiring(0b111111, true);
    assert_eq!(w.levels(Command::Stop).as_slice(), &[1; 6]);
}

#[test]
fn duplicate_lines_are_found() {
    let mut w = wiring(0, true);
    assert_eq!(w.duplicate(), None);
    w.right.back.offset = w.left.enable.unwrap().offset;
    assert_eq!(w.duplicate(), Some(12));
}
