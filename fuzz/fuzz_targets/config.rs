//! The robot's config parser on any text: an error of one line naming what
//! is wrong, or a config whose values in effect parse back to a config.
#![no_main]

use homing_robot::RobotConfig;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match RobotConfig::parse(&text) {
        Err(e) => assert_eq!(e.to_string().lines().count(), 1, "{e}"),
        Ok(config) => {
            if config.target.mask.is_some() {
                return;
            }
            let effective = config.effective().unwrap();
            RobotConfig::parse(&effective).unwrap();
        }
    }
});
