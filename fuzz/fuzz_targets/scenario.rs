//! The scenario parser on any text: an error of one line, or a scenario whose
//! world steps and renders (at most 160×120 here, to stay fast) without a panic.
#![no_main]

use homing_core::Command;
use homing_robot::sim::{Scenario, World};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match Scenario::parse(&text) {
        Err(e) => assert_eq!(e.to_string().lines().count(), 1, "{e}"),
        Ok(mut s) => {
            s.camera.width = s.camera.width.min(160);
            s.camera.height = s.camera.height.min(120);
            s.object.mask = None;
            s.object.size_m = None;
            let mut world = World::new(s.clone(), None);
            let mut frame = vec![0u8; s.camera.width * s.camera.height];
            for command in [Command::Forward, Command::SpinLeft, Command::TurnRight] {
                world.drive(command);
                world.step();
                world.render(&mut frame);
            }
        }
    }
});
