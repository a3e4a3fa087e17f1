//! The bad-input catalogue: broken files, lying sizes and bad values given to
//! every command of the `homing` binary. Each case asserts the exit code (2
//! for usage and config errors, 1 for runtime errors, 0 where the input is
//! valid), that an error is one non-empty line on stderr naming the input and
//! the problem, that nothing panicked or died of a signal, that it ended
//! within 60 s, and, on the host, that it ran within 1 GiB of address space
//! (`ulimit -v`; under qemu the emulator itself needs more, so there only the
//! other checks apply).

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The repository, where the commands run.
const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

/// A scratch folder of one case, removed at the end.
struct Scratch(PathBuf);

impl Scratch {
    fn new(case: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("homing-bad-{}-{case}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }

    /// Writes `bytes` to `name` in the folder; its path as a string.
    fn file(&self, name: &str, bytes: &[u8]) -> String {
        let path = self.0.join(name);
        std::fs::write(&path, bytes).unwrap();
        path.to_str().unwrap().to_owned()
    }

    fn path(&self, name: &str) -> String {
        self.0.join(name).to_str().unwrap().to_owned()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// What a run gave.
struct Ran {
    code: i32,
    stderr: String,
}

/// Runs `homing args` with the time and memory bounds.
fn run(args: &[&str]) -> Ran {
    let exe = env!("CARGO_BIN_EXE_homing");
    let runner = std::env::var("HOMING_TEST_RUNNER").unwrap_or_default();
    let mut cmd = if runner.is_empty() {
        let mut c = Command::new("bash");
        c.args(["-c", "ulimit -v 1048576 && exec \"$@\"", "bash", exe]);
        c
    } else {
        let mut words = runner.split_whitespace();
        let mut c = Command::new(words.next().unwrap());
        c.args(words).arg(exe);
        c
    };
    let mut child = cmd
        .args(args)
        .current_dir(ROOT)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr.read_to_string(&mut s);
        s
    });
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("homing {args:?} ran over 60 s");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let stderr = reader.join().unwrap();
    let Some(code) = status.code() else {
        panic!("homing {args:?} died of a signal: {status:?}\n{stderr}");
    };
    assert!(
        !stderr.contains("panicked"),
        "homing {args:?} panicked:\n{stderr}"
    );
    Ran { code, stderr }
}

/// The run must fail with `code` and one line holding every one of `needles`.
fn fails(args: &[&str], code: i32, needles: &[&str]) {
    let r = run(args);
    assert_eq!(
        r.code, code,
        "homing {args:?}: exit {}, stderr:\n{}",
        r.code, r.stderr
    );
    let lines: Vec<&str> = r.stderr.lines().collect();
    assert_eq!(
        lines.len(),
        1,
        "homing {args:?}: not one line:\n{}",
        r.stderr
    );
    assert!(
        lines[0].starts_with("homing: ") && lines[0].len() > 10,
        "{}",
        lines[0]
    );
    for n in needles {
        assert!(
            lines[0].contains(n),
            "homing {args:?}: {n:?} not in: {}",
            lines[0]
        );
    }
}

/// The run must succeed (the input is valid).
fn works(args: &[&str]) {
    let r = run(args);
    assert_eq!(r.code, 0, "homing {args:?}: exit {}:\n{}", r.code, r.stderr);
}

fn png(w: u32, h: u32, level: u8) -> Vec<u8> {
    let img = image::GrayImage::from_pixel(w, h, image::Luma([level]));
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(Path::new(ROOT).join(name)).unwrap()
}

/// Random bytes, reproducibly.
fn noise(n: usize, seed: u64) -> Vec<u8> {
    let mut rng = homing_capture::synthetic::Rng::new(seed);
    (0..n).map(|_| rng.below(256) as u8).collect()
}

/// Declares one case: `case!(name, dir => [args...], fails CODE, [needles...])`
/// or `case!(name, dir => [args...], works)`; `dir` is the case's scratch
/// folder, and the arguments may also be a block giving an array of strings.
macro_rules! case {
    ($name:ident, $dir:ident => [$($arg:expr),* $(,)?], $($rest:tt)*) => {
        case!(@emit $name, $dir, vec![$($arg.to_string()),*], $($rest)*);
    };
    ($name:ident, $dir:ident => $args:block, $($rest:tt)*) => {
        case!(@emit $name, $dir, $args.iter().map(|s| s.to_string()).collect(), $($rest)*);
    };
    (@emit $name:ident, $dir:ident, $args:expr, fails $code:expr, [$($n:expr),* $(,)?]) => {
        #[test]
        fn $name() {
            let $dir = Scratch::new(stringify!($name));
            let args: Vec<String> = $args;
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            fails(&args, $code, &[$($n),*]);
            drop($dir);
        }
    };
    (@emit $name:ident, $dir:ident, $args:expr, works) => {
        #[test]
        fn $name() {
            let $dir = Scratch::new(stringify!($name));
            let args: Vec<String> = $args;
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            works(&args);
            drop($dir);
        }
    };
}

// detect: broken, empty, lying and odd images.
case!(detect_empty_png, d => ["detect", d.file("empty.png", b"")], fails 1, ["empty.png"]);
case!(detect_png_cut_in_its_signature, d => ["detect", d.file("cut.png", &fixture("fixtures/target.png")[..6])], fails 1, ["cut.png"]);
case!(detect_png_cut_in_its_header, d => ["detect", d.file("cut.png", &fixture("fixtures/target.png")[..30])], fails 1, ["cut.png"]);
case!(detect_png_cut_in_its_data, d => ["detect", d.file("cut.png", &fixture("fixtures/target.png")[..200])], fails 1, ["cut.png"]);
case!(detect_png_cut_in_half, d => { let b = fixture("fixtures/target.png"); ["detect".to_string(), d.file("half.png", &b[..b.len() / 2])] }, fails 1, ["half.png"]);
case!(detect_random_bytes_as_png, d => ["detect", d.file("noise.png", &noise(5000, 1))], fails 1, ["noise.png", "format"]);
case!(detect_empty_jpeg, d => ["detect", d.file("empty.jpg", b"")], fails 1, ["empty.jpg"]);
case!(detect_jpeg_cut_in_its_headers, d => ["detect", d.file("cut.jpg", &fixture("fixtures/target.jpg")[..40])], fails 1, ["cut.jpg", "JPEG"]);
case!(detect_jpeg_cut_in_its_scan, d => { let b = fixture("fixtures/target.jpg"); ["detect".to_string(), d.file("cut.jpg", &b[..b.len() / 2])] }, fails 1, ["cut.jpg", "data ends after"]);
case!(detect_random_bytes_after_a_jpeg_start, d => { let mut b = vec![0xFF, 0xD8]; b.extend(noise(3000, 2)); ["detect".to_string(), d.file("noise.jpg", &b)] }, fails 1, ["noise.jpg"]);
case!(detect_pgm_claiming_10_gigapixels, d => { let mut b = b"P5\n100000 100000\n255\n".to_vec(); b.extend(noise(64, 3)); ["detect".to_string(), d.file("huge.pgm", &b)] }, fails 1, ["huge.pgm"]);
case!(detect_png_claiming_65535_squared, d => { let mut b = png(4, 4, 200); b[16..20].copy_from_slice(&65535u32.to_be_bytes()); b[20..24].copy_from_slice(&65535u32.to_be_bytes()); ["detect".to_string(), d.file("huge.png", &b)] }, fails 1, ["huge.png"]);
case!(detect_jpeg_claiming_60000_squared, d => { let mut b = fixture("fixtures/target.jpg"); let sof = b.windows(2).position(|w| w == [0xFF, 0xC0]).unwrap(); b[sof + 5..sof + 9].copy_from_slice(&[0xEA, 0x60, 0xEA, 0x60]); ["detect".to_string(), d.file("huge.jpg", &b)] }, fails 1, ["huge.jpg"]);
case!(detect_truncated_bmp, d => { let mut out = std::io::Cursor::new(Vec::new()); image::GrayImage::new(50, 50).write_to(&mut out, image::ImageFormat::Bmp).unwrap(); let b = out.into_inner(); ["detect".to_string(), d.file("cut.bmp", &b[..b.len() / 3])] }, fails 1, ["cut.bmp"]);
case!(detect_random_bytes_as_bmp, d => { let mut b = b"BM".to_vec(); b.extend(noise(200, 4)); ["detect".to_string(), d.file("noise.bmp", &b)] }, fails 1, ["noise.bmp"]);
case!(detect_a_1x1_image, d => ["detect", d.file("dot.png", &png(1, 1, 0))], fails 1, ["dot.png", "larger than the 1x1 frame"]);
case!(detect_a_1x5000_image, d => ["detect", d.file("line.png", &png(1, 5000, 0))], fails 1, ["line.png", "larger than the 1x5000 frame"]);
case!(detect_a_5000x41_image_works, d => ["detect", d.file("wide.png", &png(5000, 41, 200))], works);
case!(detect_a_folder, d => ["detect", d.path("")], fails 1, ["homing-bad"]);
case!(detect_a_missing_file, d => ["detect", d.path("missing.png")], fails 1, ["missing.png", "no such file"]);
#[test]
fn detect_a_non_utf8_file_name_works() {
    use std::os::unix::ffi::OsStrExt;
    let d = Scratch::new("non-utf8");
    let path = d.0.join(std::ffi::OsStr::from_bytes(b"caf\xE9.png"));
    std::fs::write(&path, fixture("fixtures/target.png")).unwrap();
    let runner = std::env::var("HOMING_TEST_RUNNER").unwrap_or_default();
    let mut words = runner.split_whitespace();
    let exe = env!("CARGO_BIN_EXE_homing");
    let mut cmd = match words.next() {
        Some(program) => {
            let mut c = Command::new(program);
            c.args(words).arg(exe);
            c
        }
        None => Command::new(exe),
    };
    let out = cmd.arg("detect").arg(&path).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("object at"));
}
case!(detect_median_0, d => ["detect", "--median", "0", "fixtures/target.png"], fails 2, ["--median", "0"]);
case!(detect_median_negative, d => ["detect", "--median", "-1", "fixtures/target.png"], fails 2, ["--median", "-1"]);
case!(detect_median_even, d => ["detect", "--median", "4", "fixtures/target.png"], fails 2, ["--median", "odd"]);
case!(detect_median_256, d => ["detect", "--median", "257", "fixtures/target.png"], fails 2, ["--median", "257"]);
case!(detect_median_huge, d => ["detect", "--median", "99999999999999999999999", "fixtures/target.png"], fails 2, ["--median"]);
case!(detect_median_not_a_number, d => ["detect", "--median", "five", "fixtures/target.png"], fails 2, ["--median", "five"]);
case!(detect_bright_256, d => ["detect", "--bright", "256", "fixtures/target.png"], fails 2, ["--bright", "256"]);
case!(detect_bright_negative, d => ["detect", "--bright", "-1", "fixtures/target.png"], fails 2, ["--bright", "-1"]);
case!(detect_min_count_negative, d => ["detect", "--min-count", "-5", "fixtures/target.png"], fails 2, ["--min-count", "-5"]);
case!(detect_min_count_huge, d => ["detect", "--min-count", "99999999999", "fixtures/target.png"], fails 2, ["--min-count"]);
case!(detect_window_zero, d => ["detect", "--window", "0x0", "fixtures/target.png"], fails 2, ["--window", "0x0"]);
case!(detect_window_not_a_size, d => ["detect", "--window", "big", "fixtures/target.png"], fails 2, ["--window", "big"]);
case!(detect_window_larger_than_the_image, d => ["detect", "--window", "999x5", "fixtures/target.png"], fails 1, ["target.png", "999x5"]);
case!(detect_mask_missing, d => ["detect", "--mask", d.path("no.png"), "fixtures/target.png"], fails 1, ["no.png"]);
case!(detect_mask_empty, d => ["detect", "--mask", d.file("black.png", &png(9, 9, 0)), "fixtures/target.png"], fails 2, ["--mask", "black.png", "empty"]);
case!(detect_mode_junk, d => ["detect", "--mode", "junk", "fixtures/target.png"], fails 2, ["--mode", "junk", "first, best"]);
case!(detect_angle_out_of_range, d => ["detect", "--angles=0,100", "fixtures/target.png"], fails 2, ["--angles", "100"]);
case!(detect_angle_not_a_number, d => ["detect", "--angles=zero", "fixtures/target.png"], fails 2, ["--angles", "zero"]);
case!(detect_angles_decreasing, d => ["detect", "--angles=30,0", "fixtures/target.png"], fails 2, ["--angles", "increase"]);

// filter
case!(filter_a_truncated_jpeg, d => ["filter", "fixtures/capture/truncated.jpg", d.path("out.png")], fails 1, ["truncated.jpg"]);
case!(filter_into_a_missing_folder, d => ["filter", "fixtures/target.png", d.path("no/such/out.png")], fails 1, ["out.png", "cannot write"]);
case!(filter_to_an_unknown_format, d => ["filter", "fixtures/target.png", d.path("out.xyz")], fails 1, ["out.xyz"]);
case!(filter_median_0, d => ["filter", "--median", "0", "fixtures/target.png", d.path("out.png")], fails 2, ["--median"]);

// grab: videos and folders, broken and lying.
case!(grab_an_empty_avi, d => ["grab", d.file("empty.avi", b"")], fails 1, ["empty.avi"]);
case!(grab_random_bytes_as_avi, d => ["grab", d.file("noise.avi", &noise(4000, 5))], fails 1, ["noise.avi", "neither an AVI"]);
case!(grab_an_avi_claiming_a_4_gib_chunk, d => { let mut b = b"RIFF\x40\x00\x00\x00AVI LIST\x30\x00\x00\x00movi00dc\xFF\xFF\xFF\xFF".to_vec(); b.extend(noise(100, 6)); ["grab".to_string(), d.file("huge.avi", &b), "--frames".into(), "3".into()] }, fails 1, ["huge.avi", "no frame read", "claims 4294967295 bytes"]);
case!(grab_an_avi_claiming_1_7_gb, d => { let mut b = b"RIFF\x40\x00\x00\x00AVI LIST\x30\x00\x00\x00movi00dc".to_vec(); b.extend(0x6A00_0000u32.to_le_bytes()); b.extend(b"\xFF\xD8"); ["grab".to_string(), d.file("lying.avi", &b), "--frames".into(), "1".into()] }, fails 1, ["lying.avi"]);
case!(grab_an_avi_cut_in_its_frames, d => { let b = fixture("fixtures/capture/clip.avi"); ["grab".to_string(), d.file("cut.avi", &b[..b.len() * 3 / 4])] }, works);
case!(grab_an_avi_cut_in_its_headers, d => ["grab", d.file("cut.avi", &fixture("fixtures/capture/clip.avi")[..30])], fails 1, ["cut.avi"]);
case!(grab_an_mjpeg_with_junk_between_frames, d => { let mut b = fixture("fixtures/capture/clip.mjpeg"); b.splice(3079..3079, [1, 2, 3, 4, 5]); ["grab".to_string(), d.file("junk.mjpeg", &b)] }, works);
case!(grab_a_truncated_mjpeg, d => { let b = fixture("fixtures/capture/clip.mjpeg"); ["grab".to_string(), d.file("cut.mjpeg", &b[..100])] }, fails 1, ["cut.mjpeg", "no frame read"]);
case!(grab_random_bytes_after_a_jpeg_start, d => { let mut b = vec![0xFF, 0xD8]; b.extend(noise(8000, 7)); ["grab".to_string(), d.file("noise.mjpeg", &b)] }, fails 1, ["noise.mjpeg", "no frame read"]);
case!(grab_frames_0, d => ["grab", "fixtures/capture/clip.avi", "--frames", "0"], fails 2, ["--frames", "0"]);
case!(grab_frames_not_a_number, d => ["grab", "fixtures/capture/clip.avi", "--frames", "ten"], fails 2, ["--frames", "ten"]);
case!(grab_dev_null, d => ["grab", "/dev/null"], fails 1, ["/dev/null", "not a V4L2 camera"]);
case!(grab_a_format_homing_does_not_read, d => ["grab", "/dev/video0", "--format", "RGB3"], fails 2, ["--format", "RGB3"]);
case!(grab_width_0, d => ["grab", "/dev/video0", "--width", "0"], fails 2, ["--width", "0"]);
case!(grab_timeout_0, d => ["grab", "/dev/video0", "--timeout-ms", "0"], fails 2, ["--timeout-ms"]);
case!(grab_a_missing_file, d => ["grab", d.path("nothing.avi")], fails 1, ["nothing.avi"]);
case!(grab_an_empty_folder, d => ["grab", d.path("")], fails 1, ["homing-bad", "no"]);

// bench
case!(bench_width_100000, d => ["bench", "--width", "100000", "--height", "100000"], fails 2, ["--width", "100000", "41..=4096"]);
case!(bench_height_10, d => ["bench", "--height", "10"], fails 2, ["--height", "10"]);
case!(bench_reps_0, d => ["bench", "--reps", "0"], fails 2, ["--reps", "0"]);
case!(bench_median_even, d => ["bench", "--median", "4"], fails 2, ["--median"]);
case!(bench_input_truncated, d => ["bench", "--input", "fixtures/capture/truncated.jpg"], fails 1, ["truncated.jpg"]);
case!(bench_input_too_small, d => ["bench", "--input", d.file("small.png", &png(20, 20, 100))], fails 2, ["20x20", "41x41"]);
case!(bench_stage_unknown, d => ["bench", "--stage", "everything"], fails 2, ["--stage", "everything"]);

// motors test: configs broken every way.
case!(motors_config_missing, d => ["motors", "test", "--config", d.path("none.toml")], fails 1, ["none.toml", "cannot read"]);
case!(motors_config_bad_syntax, d => ["motors", "test", "--config", d.file("m.toml", b"[motors\nchip = 1\n")], fails 2, ["m.toml:1", "TOML"]);
case!(motors_config_unknown_field, d => ["motors", "test", "--config", d.file("m.toml", b"[motors]\nchip = \"c\"\nchipp = 1\nleft = { forward = 0, back = 1 }\nright = { forward = 2, back = 3 }\n")], fails 2, ["m.toml:3", "unknown field `chipp`"]);
case!(motors_line_not_a_number, d => ["motors", "test", "--config", d.file("m.toml", b"[motors]\nchip = \"c\"\nleft = { forward = \"zero\", back = 1 }\nright = { forward = 2, back = 3 }\n")], fails 2, ["m.toml:3", "motors.left.forward", "\"zero\"", "an offset from 0 to 4294967295"]);
case!(motors_line_too_large, d => ["motors", "test", "--config", d.file("m.toml", b"[motors]\nchip = \"c\"\nleft = { forward = 99999999999, back = 1 }\nright = { forward = 2, back = 3 }\n")], fails 2, ["m.toml:3", "motors.left.forward", "99999999999"]);
case!(motors_deadman_0, d => ["motors", "test", "--config", d.file("m.toml", b"[motors]\nchip = \"c\"\ndeadman_ms = 0\nleft = { forward = 0, back = 1 }\nright = { forward = 2, back = 3 }\n")], fails 2, ["m.toml", "motors.deadman_ms", "1 to 60000"]);
case!(motors_line_used_twice, d => ["motors", "test", "--config", d.file("m.toml", b"[motors]\nchip = \"c\"\nleft = { forward = 0, back = 1 }\nright = { forward = 1, back = 3 }\n")], fails 2, ["m.toml", "line 1 is configured twice"]);
case!(motors_no_motors_section, d => ["motors", "test", "--config", d.file("m.toml", b"[camera]\nwidth = 320\n")], fails 2, ["m.toml", "[motors]"]);
case!(motors_step_0, d => ["motors", "test", "--config", "fixtures/motors-dry.toml", "--step-ms", "0"], fails 2, ["--step-ms"]);
case!(motors_chip_not_found, d => ["motors", "test", "--config", d.file("m.toml", b"[motors]\nchip = \"/dev/no-such-gpiochip\"\nleft = { forward = 0, back = 1 }\nright = { forward = 2, back = 3 }\n")], fails 1, ["no-such-gpiochip", "not found"]);
case!(motors_config_is_an_image, d => ["motors", "test", "--config", "fixtures/target.png"], fails 1, ["target.png"]);

// run
case!(run_a_missing_source, d => ["run", "--source", d.path("none.mjpeg")], fails 1, ["none.mjpeg"]);
case!(run_a_bad_config, d => ["run", "--config", d.file("r.toml", b"[track]\nalpha = 2\n"), "--source", "fixtures/target.png"], fails 2, ["r.toml", "track.alpha"]);
case!(run_median_even, d => ["run", "--median", "4", "--source", "fixtures/target.png"], fails 2, ["--median"]);
case!(run_angle_out_of_range, d => ["run", "--angles=0,100", "--source", "fixtures/target.png"], fails 2, ["--angles", "100"]);
case!(run_frames_0, d => ["run", "--frames", "0", "--source", "fixtures/target.png"], fails 2, ["--frames"]);
case!(run_window_larger_than_the_frame, d => ["run", "--window", "400x40", "--source", "fixtures/target.png"], fails 1, ["400x40", "320x240"]);
case!(run_a_mask_that_is_not_an_image, d => ["run", "--mask", d.file("m.png", b"not a png"), "--source", "fixtures/target.png"], fails 2, ["m.png"]);
case!(run_telemetry_into_a_missing_folder, d => ["run", "--telemetry", d.path("no/t.jsonl"), "--source", "fixtures/target.png"], fails 1, ["t.jsonl", "cannot write telemetry"]);
case!(run_a_truncated_recording_works, d => { let b = fixture("fixtures/capture/clip.mjpeg"); ["run".to_string(), "--quiet".into(), "--window".into(), "9x9".into(), "--source".into(), d.file("cut.mjpeg", &b[..b.len() - 300])] }, works);

// sim
case!(sim_unknown_scenario, d => ["sim", "--scenario", "nowhere"], fails 2, ["nowhere", "built-in scenario"]);
case!(sim_scenario_out_of_range, d => ["sim", "--scenario", d.file("s.toml", b"name = \"s\"\nframes = 10\n[camera]\nfov_deg = 200\n[object]\nx = 1\ny = 0\n")], fails 2, ["s.toml", "camera.fov_deg", "10 to 170"]);
case!(sim_scenario_wrong_type, d => ["sim", "--scenario", d.file("s.toml", b"name = \"s\"\nframes = \"many\"\n[object]\nx = 1\ny = 0\n")], fails 2, ["s.toml:2", "frames", "invalid type"]);
case!(sim_scenario_unknown_field, d => ["sim", "--scenario", d.file("s.toml", b"name = \"s\"\nframes = 10\nspeed = 3\n[object]\nx = 1\ny = 0\n")], fails 2, ["s.toml:3", "unknown field `speed`"]);
case!(sim_scenario_bad_syntax, d => ["sim", "--scenario", d.file("s.toml", b"name = \"s\nframes = 10\n")], fails 2, ["s.toml:1", "TOML"]);
case!(sim_scenario_missing_mask, d => ["sim", "--scenario", d.file("s.toml", b"name = \"s\"\nframes = 10\n[object]\nx = 1\ny = 0\nmask = \"gone.png\"\nsize_m = 0.5\n")], fails 2, ["gone.png"]);
case!(sim_frames_0, d => ["sim", "--frames", "0"], fails 2, ["--frames"]);
case!(sim_seed_not_a_number, d => ["sim", "--seed", "x"], fails 2, ["--seed", "x"]);
case!(sim_record_into_a_file, d => ["sim", "--quiet", "--frames", "2", "--record", d.file("f", b"")], fails 1, ["cannot create"]);

// config check
case!(config_missing, d => ["config", "check", d.path("none.toml")], fails 1, ["none.toml", "cannot read"]);
case!(config_bad_syntax, d => ["config", "check", d.file("c.toml", b"[camera]\nwidth = = 3\n")], fails 2, ["c.toml:2", "TOML"]);
case!(config_unknown_section, d => ["config", "check", d.file("c.toml", b"[cameras]\nwidth = 3\n")], fails 2, ["c.toml:1", "cameras"]);
case!(config_out_of_range, d => ["config", "check", d.file("c.toml", b"[camera]\nwidth = 100000\n")], fails 2, ["c.toml", "camera.width", "100000", "1 to 8192"]);
case!(config_wrong_type, d => ["config", "check", d.file("c.toml", b"[steer]\ndead_band = \"wide\"\n")], fails 2, ["c.toml:2", "steer.dead_band", "invalid type"]);
case!(config_bands_out_of_order, d => ["config", "check", d.file("c.toml", b"[[detect.band]]\nfrom = 0\nmedian = 5\n[[detect.band]]\nfrom = 0\nmedian = 7\n")], fails 2, ["c.toml", "detect.band[1]", "increasing"]);
case!(config_mask_missing, d => ["config", "check", d.file("c.toml", b"[target]\nmask = \"gone.png\"\n")], fails 2, ["gone.png"]);
case!(config_the_shipped_one_works, d => ["config", "check", "deploy/homing.toml"], works);
