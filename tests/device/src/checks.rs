//! The checks, in the order they run. Each returns what it measured or why
//! it failed; [`all`] prints one line per check.

use std::fs;
use std::os::fd::AsRawFd;
use std::thread;
use std::time::{Duration, Instant};

use v4l::v4l2::vidioc;
use v4l::v4l_sys::v4l2_control;

use crate::feeder::Feeder;
use crate::gpio::{self, Sampler};
use crate::homing::{self, Homing, User};
use crate::scene::{Scene, HEIGHT, WIDTH};
use crate::Setup;

/// The robot's user: in groups `video` (44) and `gpio` (997), as
/// deploy/99-homing.rules and the README set it up.
const ROBOT: User = User {
    uid: 1000,
    gid: 1000,
    groups: &[44, 997],
};
/// A user in neither group.
const OUTSIDER: User = User {
    uid: 1001,
    gid: 1001,
    groups: &[],
};
/// The fail-safe's deadman time in the test config, ms.
const DEADMAN_MS: u64 = 300;
/// The feeder's frame rate.
const FPS: u32 = 15;
/// vivid's "Disconnect" button (VIVID_CID_VIVID_BASE + 65).
const VIVID_DISCONNECT: u32 = 0x00f0_f041;

type Check = Result<String, String>;

/// Runs every check; one `Err(())` per failed check.
pub fn all(s: &Setup) -> Vec<Result<(), ()>> {
    let mut results = Vec::new();
    let mut check = |name: &str, result: Check| {
        match &result {
            Ok(detail) => println!("device-check: PASS {name}: {detail}"),
            Err(why) => println!("device-check: FAIL {name}: {why}"),
        }
        results.push(result.map(|_| ()).map_err(|_| ()));
    };
    let sampler = Sampler::start(s.lines.clone().into());
    check("devices lists the vivid camera", devices(s));
    check("grab YUYV 640x480", grab(s, "YUYV"));
    check("grab GREY 640x480", grab(s, "GREY"));
    check("outside the video group", outsider_camera(s));
    check("outside the gpio group", outsider_gpio(s));
    check("a busy line", busy_line(s, &sampler));
    if let Some(loopback) = &s.loopback {
        match Feeder::start(loopback, FPS, Scene::Centre) {
            Ok(feeder) => {
                let config = write_config(s, loopback, "MJPG", 500);
                check("MJPEG centroids", centroids(s, &config, &feeder));
                check("MJPEG after a timeout", after_timeout(s, &config, &feeder));
                check("closed loop", closed_loop(s, &config, &feeder, &sampler));
                check("faults", faults(s, &config, &feeder, &sampler));
            }
            Err(e) => check("MJPEG feeder", Err(e.to_string())),
        }
    }
    // vivid's colour bars end in a black bar, which the robot turns towards;
    // it must not arrive there before the camera is unplugged.
    let config = write_config(s, &s.camera, "YUYV", 1000);
    check("camera unplugged and back", removed(s, &config, &sampler));
    results
}

/// The robot config for the tests: `camera` in `format`, the gpio-sim chip,
/// arrived when the object is `arrive` ‰ of the frame width.
fn write_config(s: &Setup, camera: &str, format: &str, arrive: u16) -> String {
    let path = format!("/tmp/robot-{format}-{arrive}.toml");
    let text = format!(
        "[camera]\ndevice = \"{camera}\"\nwidth = {WIDTH}\nheight = {HEIGHT}\nfps = {FPS}\n\
         formats = [\"{format}\"]\ntimeout_ms = 1000\n\
         [target]\nangles = [0]\n\
         [track]\nsearch = \"stop\"\n[steer]\narrive_width = {arrive}\n\
         [motors]\nbackend = \"gpio\"\nchip = \"{}\"\ndeadman_ms = {DEADMAN_MS}\n\
         left = {{ forward = 0, back = 1 }}\nright = {{ forward = 2, back = 3 }}\n",
        s.chip
    );
    fs::write(&path, text).expect("/tmp is writable");
    path
}

fn ok_exit(e: &homing::Ended, want: i32) -> Result<(), String> {
    match e.code() {
        Ok(c) if c == want => Ok(()),
        Ok(c) => Err(format!(
            "exit {c}, want {want}; stderr: {}",
            oneline(&e.stderr)
        )),
        Err(why) => Err(format!("{why}; stderr: {}", oneline(&e.stderr))),
    }
}

fn devices(s: &Setup) -> Check {
    let e = homing::run(&s.homing, ROBOT, "devices", &["devices"], secs(30)).map_err(str)?;
    ok_exit(&e, 0)?;
    let out = &e.stdout;
    let header = format!("{}: ", s.camera);
    let block: String = out
        .split_inclusive('\n')
        .skip_while(|l| !l.starts_with(&header))
        .enumerate()
        .take_while(|(i, l)| *i == 0 || l.starts_with(' '))
        .map(|(_, l)| l)
        .collect();
    for want in ["vivid", "  YUYV (", "  GREY (", "640x480"] {
        if !block.contains(want) {
            return Err(format!("no {want:?} for {}; stdout:\n{out}", s.camera));
        }
    }
    Ok(format!(
        "{}, {} formats",
        block.lines().next().unwrap_or(""),
        block
            .lines()
            .filter(|l| l.starts_with("  ") && !l.starts_with("    "))
            .count()
    ))
}

fn grab(s: &Setup, format: &str) -> Check {
    let args = [
        "grab", &s.camera, "--format", format, "--width", "640", "--height", "480", "--frames",
        "5", "--json",
    ];
    let e =
        homing::run(&s.homing, ROBOT, &format!("grab-{format}"), &args, secs(60)).map_err(str)?;
    ok_exit(&e, 0)?;
    let frames: Vec<&str> = e.stdout.lines().filter(|l| l.starts_with('{')).collect();
    if frames.len() != 5 {
        return Err(format!(
            "{} frames, want 5; stdout: {}",
            frames.len(),
            e.stdout
        ));
    }
    for f in &frames {
        if field(f, "width") != Some(640.0) || field(f, "height") != Some(480.0) {
            return Err(format!("a frame not 640x480: {f}"));
        }
    }
    Ok(format!(
        "5 frames of 640x480 ({})",
        e.stderr.lines().next().unwrap_or("").trim()
    ))
}

fn outsider_camera(s: &Setup) -> Check {
    let args = ["grab", &s.camera, "--frames", "1"];
    let e = homing::run(&s.homing, OUTSIDER, "outsider-camera", &args, secs(30)).map_err(str)?;
    ok_exit(&e, 1)?;
    one_line_with(&e, &["ermission", &s.camera])
}

fn outsider_gpio(s: &Setup) -> Check {
    let config = write_config(s, &s.camera, "YUYV", 500);
    let args = ["motors", "test", "--config", &config];
    let e = homing::run(&s.homing, OUTSIDER, "outsider-gpio", &args, secs(30)).map_err(str)?;
    ok_exit(&e, 1)?;
    one_line_with(&e, &["ermission", &s.chip])
}

/// stderr has one error line (`homing: ...`, the last), holding every one of `words`.
fn one_line_with(e: &homing::Ended, words: &[&str]) -> Check {
    let lines: Vec<&str> = e
        .errors()
        .into_iter()
        .filter(|l| l.starts_with("homing: "))
        .collect();
    let last = e.stderr.lines().last().unwrap_or("");
    match lines.as_slice() {
        [line] if *line == last && words.iter().all(|w| line.contains(w)) => {
            Ok(format!("exit 1: {line}"))
        }
        _ => Err(format!(
            "want one error line with {words:?}; stderr: {:?}",
            e.stderr
        )),
    }
}

fn busy_line(s: &Setup, sampler: &Sampler) -> Check {
    let holder = gpio::hold(&s.chip, 2, "device-test-holder")?;
    let config = write_config(s, &s.camera, "YUYV", 500);
    let before = sampler.changes().len();
    let e = homing::run(
        &s.homing,
        ROBOT,
        "busy",
        &["run", "--config", &config],
        secs(30),
    )
    .map_err(str)?;
    drop(holder);
    ok_exit(&e, 1)?;
    let detail = one_line_with(&e, &["busy", "device-test-holder"])?;
    let driven: Vec<_> = sampler.changes()[before..]
        .iter()
        .map(|c| c.command)
        .collect();
    if !driven.is_empty() {
        return Err(format!("the lines changed: {driven:?}"));
    }
    Ok(format!("{detail}; no line changed"))
}

fn centroids(s: &Setup, config: &str, feeder: &Feeder) -> Check {
    let mut detail = Vec::new();
    for scene in [Scene::Left, Scene::Centre, Scene::Right] {
        feeder.show(scene);
        thread::sleep(Duration::from_millis(300));
        let args = [
            "run",
            "--config",
            config,
            "--dry-run",
            "--telemetry",
            "-",
            "--frames",
            "10",
            "--quiet",
            "--window",
            "48x48",
        ];
        let e = homing::run(&s.homing, ROBOT, "centroids", &args, secs(60)).map_err(str)?;
        ok_exit(&e, 0)?;
        let (cx, cy, side) = scene.object(0).expect("the scene has an object");
        let want_x = (cx - side as f64 / 2.0).round() + (side as f64 - 1.0) / 2.0;
        let want_y = (cy - side as f64 / 2.0).round() + (side as f64 - 1.0) / 2.0;
        let records: Vec<&str> = e.stdout.lines().collect();
        if records.len() != 10 {
            return Err(format!("{scene:?}: {} records, want 10", records.len()));
        }
        let mut worst = 0f64;
        for r in &records {
            let (x, y) = match (field(r, "centroid_x"), field(r, "centroid_y")) {
                (Some(x), Some(y)) => (x, y),
                _ => return Err(format!("{scene:?}: no object in {r}")),
            };
            let off = (x - want_x).abs().max((y - want_y).abs());
            if off > 2.0 {
                return Err(format!(
                    "{scene:?}: centroid ({x}, {y}), want ({want_x}, {want_y}) ±2"
                ));
            }
            worst = worst.max(off);
        }
        detail.push(format!(
            "{scene:?} ({want_x}, {want_y}) within {worst:.2} px"
        ));
    }
    Ok(format!("10 frames each: {}", detail.join(", ")))
}

/// `homing run` on the loopback camera while the feeder pauses for longer
/// than the capture timeout: no frame inside the pause (an old picture
/// handed out again after the restart), then frames at the feeder's rate.
fn after_timeout(s: &Setup, config: &str, feeder: &Feeder) -> Check {
    feeder.show(Scene::Centre);
    feeder.resume();
    let args = [
        "run",
        "--config",
        config,
        "--dry-run",
        "--telemetry",
        "-",
        "--frames",
        "60",
        "--quiet",
    ];
    let robot = Homing::start(&s.homing, ROBOT, "after-timeout", &args).map_err(str)?;
    thread::sleep(secs(2));
    feeder.pause();
    thread::sleep(Duration::from_millis(1500));
    feeder.resume();
    let e = robot.wait(secs(60)).map_err(str)?;
    ok_exit(&e, 0)?;
    let t: Vec<f64> = e.stdout.lines().filter_map(|l| field(l, "t_ms")).collect();
    let dropped: f64 = e.stdout.lines().filter_map(|l| field(l, "dropped")).sum();
    let gaps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    // The pause is one gap of at least its length: a frame inside it would be
    // an old picture handed out again.
    let long = gaps.iter().filter(|&&g| g > 300.0).count();
    let pause = gaps.iter().fold(0f64, |a, &g| a.max(g));
    let after = gaps.iter().rev().take(20).fold(0f64, |a, &g| a.max(g));
    // Under emulation a frame may be dropped now and then; the stale-frame
    // bug counted the whole stream since the writer started (~100).
    if t.len() != 60 || long != 1 || pause < 1400.0 || after > 200.0 || dropped > 3.0 {
        return Err(format!(
            "{} records, {long} gaps over 300 ms, the longest {pause:.0} ms (the pause is 1500), \
             worst of the last 20 gaps {after:.0} ms, {dropped} dropped; frame times {t:?}; stderr: {}",
            t.len(),
            oneline(&e.stderr)
        ));
    }
    Ok(format!(
        "one gap of {pause:.0} ms for the 1500 ms pause, no frame inside it; 60 frames, \
         the last 20 at most {after:.0} ms apart, {dropped} dropped"
    ))
}

fn closed_loop(s: &Setup, config: &str, feeder: &Feeder, sampler: &Sampler) -> Check {
    feeder.show(Scene::Left);
    thread::sleep(Duration::from_millis(300));
    let start = Instant::now();
    let robot =
        Homing::start(&s.homing, ROBOT, "loop", &["run", "--config", config]).map_err(str)?;
    let mut at = start;
    for (scene, want) in [
        (Scene::Left, "turn-left"),
        (Scene::Centre, "forward"),
        (Scene::Right, "turn-right"),
        (Scene::Near, "stop"),
    ] {
        feeder.show(scene);
        at = sampler.wait_for(want, at, secs(20)).ok_or_else(|| {
            format!(
                "showing {scene:?}: lines never read {want}; now {}; stderr: {}",
                sampler.now(),
                oneline(&robot.stderr())
            )
        })?;
    }
    let e = robot.wait(secs(20)).map_err(str)?;
    ok_exit(&e, 0)?;
    if !e.stderr.contains("reached") {
        return Err(format!("stopped but not reached: {}", oneline(&e.stderr)));
    }
    let seen: Vec<_> = sampler
        .changes()
        .into_iter()
        .filter(|c| c.at >= start)
        .map(|c| c.command)
        .collect();
    if seen.contains(&"invalid") {
        return Err(format!("an invalid line combination: {seen:?}"));
    }
    let end = e.stderr.lines().last().unwrap_or("").trim();
    Ok(format!("lines read {}; {end}", seen.join(" → ")))
}

fn faults(s: &Setup, config: &str, feeder: &Feeder, sampler: &Sampler) -> Check {
    feeder.show(Scene::Centre);
    let robot =
        Homing::start(&s.homing, ROBOT, "faults", &["run", "--config", config]).map_err(str)?;
    let result = fault_steps(feeder, sampler, &robot);
    if result.is_err() {
        robot.signal(libc::SIGKILL);
    }
    let e = robot.wait(secs(20)).map_err(str)?;
    let mut detail = result?;
    ok_exit(&e, 0)?;
    detail.push(format!(
        "exit 0 ({})",
        e.stderr.lines().last().unwrap_or("").trim()
    ));
    Ok(detail.join("; "))
}

fn fault_steps(feeder: &Feeder, sampler: &Sampler, robot: &Homing) -> Result<Vec<String>, String> {
    // Waits until the robot drives forward, then lets it drive for a while.
    let forward = |why: &str| {
        sampler
            .wait_for("forward", Instant::now(), secs(20))
            .ok_or_else(|| format!("{why}: never forward; stderr: {}", oneline(&robot.stderr())))?;
        thread::sleep(Duration::from_millis(500));
        Ok::<_, String>(())
    };
    // From a moment the robot drove forward: how long until the lines read stop.
    let stop = |since: Instant, why: &str| {
        let then = sampler.at(since);
        if then != "forward" {
            return Err(format!(
                "{why}: the lines read {then}, not forward, at the last frame; stderr: {}",
                oneline(&robot.stderr())
            ));
        }
        sampler
            .wait_for("stop", since, secs(10))
            .map(|t| t.duration_since(since).as_millis() as u64)
            .ok_or_else(|| format!("{why}: never stopped; stderr: {}", oneline(&robot.stderr())))
    };
    let mut detail = Vec::new();
    forward("centred")?;
    feeder.show(Scene::Absent);
    let t = Instant::now();
    detail.push(format!("vanished: stop after {} ms", stop(t, "vanished")?));
    // The camera goes silent: the deadman stops the motors, then the capture
    // timeout says so and restarts the stream; three times.
    let mut worst = 0;
    for round in 0..3 {
        feeder.show(Scene::Centre);
        feeder.resume();
        forward("frames again")?;
        let last = feeder.pause();
        worst = worst.max(stop(last, "camera silent")?);
        if round == 0 && !robot.wait_stderr("motors stopped until frames return", secs(10)) {
            return Err(format!(
                "no timeout message; stderr: {}",
                oneline(&robot.stderr())
            ));
        }
        thread::sleep(Duration::from_millis(1200));
    }
    if worst > DEADMAN_MS + 150 {
        return Err(format!(
            "silent camera: stop {worst} ms after the last frame (deadman {DEADMAN_MS} ms)"
        ));
    }
    detail.push(format!("camera silent: stop at worst {worst} ms after the last frame (deadman {DEADMAN_MS} ms, 3 rounds)"));
    feeder.resume();
    forward("resumed")?;
    let last = feeder.close();
    let closed = stop(last, "closed")?;
    if closed > DEADMAN_MS + 150 {
        return Err(format!(
            "loopback closed: stop {closed} ms after the last frame (deadman {DEADMAN_MS} ms)"
        ));
    }
    detail.push(format!("loopback closed: stop after {closed} ms"));
    thread::sleep(Duration::from_millis(1500));
    feeder.resume();
    forward("loopback reopened")?;
    if !robot.stderr().contains("frames again") {
        return Err(format!(
            "no 'frames again'; stderr: {}",
            oneline(&robot.stderr())
        ));
    }
    detail.push("reopened: frames again, forward".into());
    let t = Instant::now();
    robot.signal(libc::SIGTERM);
    detail.push(format!("SIGTERM: stop after {} ms", stop(t, "SIGTERM")?));
    Ok(detail)
}

/// vivid's camera is unplugged (its Disconnect button: open files get
/// ENODEV, like a USB camera pulled out) and comes back.
fn removed(s: &Setup, config: &str, sampler: &Sampler) -> Check {
    let robot =
        Homing::start(&s.homing, ROBOT, "removed", &["run", "--config", config]).map_err(str)?;
    let result = (|| {
        if !robot.wait_stderr("homing: frame ", secs(30)) {
            return Err(format!(
                "no frames from {}; stderr: {}",
                s.camera,
                oneline(&robot.stderr())
            ));
        }
        let moving = sampler.now();
        if moving == "stop" {
            return Err(format!(
                "the robot does not move on vivid's picture; stderr: {}",
                oneline(&robot.stderr())
            ));
        }
        let before = robot.stderr().len();
        let t = Instant::now();
        disconnect(&s.camera)?;
        let stopped = sampler
            .wait_for("stop", t, secs(10))
            .map(|at| at.duration_since(t).as_millis())
            .ok_or_else(|| format!("unplugged: the lines still read {}", sampler.now()))?;
        let end = Instant::now() + secs(10);
        while !robot.stderr()[before..].contains("until frames return") {
            if Instant::now() > end {
                return Err(format!(
                    "no unplug message; stderr: {}",
                    oneline(&robot.stderr())
                ));
            }
            thread::sleep(Duration::from_millis(10));
        }
        // vivid connects again once every file of the node is closed: homing
        // closed its own on ENODEV, and opens it again after its backoff.
        if !robot.wait_stderr("frames again", secs(30)) {
            return Err(format!(
                "no frames after vivid connected again; stderr: {}",
                oneline(&robot.stderr())
            ));
        }
        let again = sampler
            .wait_for(moving, Instant::now(), secs(10))
            .ok_or_else(|| format!("back: the lines read {}, not {moving}", sampler.now()))?;
        let message = robot.stderr()[before..]
            .lines()
            .find(|l| l.contains("until frames return"))
            .unwrap_or("")
            .to_owned();
        Ok(format!(
            "lines read {moving}; unplugged: stop after {stopped} ms, \"{message}\"; \
             back: {moving} again {} ms after the unplug",
            again.duration_since(t).as_millis()
        ))
    })();
    robot.signal(libc::SIGTERM);
    let e = robot.wait(secs(20)).map_err(str)?;
    let detail = result?;
    ok_exit(&e, 0)?;
    Ok(detail)
}

/// Presses vivid's Disconnect button on `camera`.
#[allow(unsafe_code, reason = "V4L2 kernel interface: VIDIOC_S_CTRL")]
fn disconnect(camera: &str) -> Result<(), String> {
    let file = fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(camera)
        .map_err(|e| format!("{camera}: {e}"))?;
    let mut control = v4l2_control {
        id: VIVID_DISCONNECT,
        value: 1,
    };
    // SAFETY: VIDIOC_S_CTRL reads and writes a v4l2_control, which `control`
    // is, and the file is open for as long as the call.
    let r = unsafe {
        libc::ioctl(
            file.as_raw_fd(),
            vidioc::VIDIOC_S_CTRL as _,
            &mut control as *mut v4l2_control,
        )
    };
    if r < 0 {
        return Err(format!(
            "{camera}: VIDIOC_S_CTRL Disconnect: {}",
            std::io::Error::last_os_error()
        ));
    }
    Ok(())
}

/// A number field of a one-line JSON object (`null` is none).
fn field(json: &str, name: &str) -> Option<f64> {
    let key = format!("\"{name}\":");
    let rest = &json[json.find(&key)? + key.len()..];
    let end = rest.find([',', '}']).unwrap_or(rest.len());
    rest[..end].trim().parse().ok()
}

fn secs(n: u64) -> Duration {
    Duration::from_secs(n)
}

fn str(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Text on one line: its lines joined by " | ".
fn oneline(text: &str) -> String {
    text.trim_end().replace('\n', " | ")
}
