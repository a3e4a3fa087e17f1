//! `device-check`: runs inside the device-test VM (`scripts/device-test`) as
//! root and exercises the real `homing` binary, as an unprivileged user,
//! against the kernel's own devices: a vivid camera, an MJPEG camera made of
//! v4l2loopback fed by us, and a gpio-sim chip whose line levels we read back.
//! Prints one `device-check: PASS|FAIL name: detail` line per check and exits
//! 0 only when every check passed.

mod checks;
mod feeder;
mod gpio;
mod homing;
mod scene;

use std::process::ExitCode;

/// Where the devices are, from the VM's /init.
pub struct Setup {
    /// The `homing` binary under test.
    pub homing: String,
    /// The vivid capture node.
    pub camera: String,
    /// The v4l2loopback node (none where the module is not built).
    pub loopback: Option<String>,
    /// The gpio-sim chip's device node.
    pub chip: String,
    /// gpio-sim's sysfs directory for the chip (holds `sim_gpioN/value`).
    pub lines: String,
}

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let mut setup = Setup {
        homing: "/bin/homing".into(),
        camera: String::new(),
        loopback: None,
        chip: String::new(),
        lines: String::new(),
    };
    while let Some(flag) = args.next() {
        let value = args.next().unwrap_or_default();
        match flag.as_str() {
            "--homing" => setup.homing = value,
            "--camera" => setup.camera = value,
            "--loopback" => setup.loopback = Some(value),
            "--chip" => setup.chip = value,
            "--lines" => setup.lines = value,
            other => {
                eprintln!("device-check: unknown flag {other}");
                return ExitCode::from(2);
            }
        }
    }
    let results = checks::all(&setup);
    // Every homing run's stderr, for the console log.
    for entry in std::fs::read_dir("/tmp").into_iter().flatten().flatten() {
        let path = entry.path();
        if path.extension().is_some_and(|e| e == "err") {
            for line in std::fs::read_to_string(&path).unwrap_or_default().lines() {
                println!("stderr {}: {line}", path.display());
            }
        }
    }
    let failed = results.iter().filter(|r| r.is_err()).count();
    println!(
        "device-check: {} of {} checks passed",
        results.len() - failed,
        results.len()
    );
    if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
