//! The `[motors]` section: what parses, what is refused, and what it opens.

use homing_drive::config::Backend;
use homing_drive::{DriveError, Line, MotorsConfig};

#[derive(serde::Deserialize)]
struct File {
    motors: MotorsConfig,
}

fn parse(text: &str) -> Result<MotorsConfig, String> {
    toml::from_str::<File>(text)
        .map(|f| f.motors)
        .map_err(|e| e.to_string())
}

#[test]
fn lines_are_offsets_or_tables() {
    let m = parse(
        r#"[motors]
        chip = "gpio-sim.0-node0"
        left = { forward = 0, back = 1, enable = 2 }
        right = { forward = 3, back = { offset = 4, active_low = true } }"#,
    )
    .unwrap();
    assert_eq!(m.backend, Backend::Gpio);
    assert_eq!(m.deadman_ms, 300);
    assert_eq!(m.left.enable, Some(Line::high(2)));
    assert_eq!(m.right.enable, None);
    assert_eq!(
        m.right.back,
        Line {
            offset: 4,
            active_low: true
        }
    );
}

#[test]
fn mistakes_are_named() {
    let base = "[motors]\nchip = \"x\"\nright = { forward = 3, back = 4 }\n";
    let missing = parse(base).unwrap_err();
    assert!(missing.contains("missing field `left`"), "{missing}");
    let typo = parse(&format!("{base}left = {{ forward = 0, bak = 1 }}")).unwrap_err();
    assert!(typo.contains("left"), "{typo}");
    let negative = parse(&format!("{base}left = {{ forward = -1, back = 1 }}")).unwrap_err();
    assert!(negative.contains("left"), "{negative}");
    let backend = parse(&format!(
        "{base}left = {{ forward = 0, back = 1 }}\nbackend = \"pwm\""
    ))
    .unwrap_err();
    assert!(backend.contains("pwm"), "{backend}");
}

#[test]
fn opening_refuses_duplicates_and_missing_chips() {
    let m = parse(
        r#"[motors]
        chip = "/dev/no-such-gpiochip"
        left = { forward = 0, back = 1 }
        right = { forward = 1, back = 2 }"#,
    )
    .unwrap();
    let e = m.open(true, Box::new(std::io::sink())).err().unwrap();
    assert!(matches!(e, DriveError::DuplicateLine(1)), "{e}");
    assert!(e.to_string().contains("line 1 is configured twice"));

    let mut m = m;
    m.right.forward.offset = 3;
    assert!(m.open(true, Box::new(std::io::sink())).is_ok());
    let e = m.open(false, Box::new(std::io::sink())).err().unwrap();
    assert!(matches!(e, DriveError::ChipNotFound { .. }), "{e}");
    assert!(e.to_string().contains("/dev/no-such-gpiochip"), "{e}");
    assert_eq!(e.kind(), homing_drive::ErrorKind::Setup);
}
