//! The per-frame decisions: the tracker's states and filter, the filter
//! schedule against a restatement, the pilot, and the automatic threshold
//! against a sort of the sampled pixels.

use homing_core::levels::auto_bright;
use homing_core::{
    Band, Command, Error, FrameRef, Measurement, Pilot, Rect, Schedule, Search, Status, Steer,
    TrackConfig, Tracker,
};
use proptest::prelude::*;

fn seen(x: f32, y: f32, size: f32) -> Option<Measurement> {
    Some(Measurement {
        x,
        y,
        width: size,
        height: size,
        angle: 0.0,
    })
}

#[test]
fn a_track_is_confirmed_after_three_hits_and_coasts_over_a_miss() {
    let mut t = Tracker::new(TrackConfig::default()).unwrap();
    assert_eq!(t.status(), Status::Searching);
    assert_eq!(t.update(0, seen(100.0, 50.0, 20.0)), Status::Tentative);
    assert_eq!(t.update(33, seen(101.0, 50.0, 20.0)), Status::Tentative);
    assert_eq!(t.update(66, seen(102.0, 50.0, 20.0)), Status::Confirmed);
    // One missed frame: coasting on the prediction, not lost.
    assert_eq!(t.update(100, None), Status::Coasting);
    assert_eq!(t.update(133, seen(104.0, 50.0, 20.0)), Status::Confirmed);
    // Lost only once not seen for lost_ms (600).
    for ms in (166..733).step_by(33) {
        assert_eq!(t.update(ms, None), Status::Coasting, "at {ms} ms");
    }
    assert_eq!(t.update(733, None), Status::Lost);
    assert_eq!(t.estimate(), None);
    assert_eq!(t.last_seen_x(), Some(104.0));
    assert_eq!(t.lost_at_ms(), 733);
}

#[test]
fn a_tentative_track_that_misses_is_dropped() {
    let mut t = Tracker::new(TrackConfig::default()).unwrap();
    t.update(0, seen(10.0, 10.0, 8.0));
    t.update(33, seen(10.0, 10.0, 8.0));
    assert_eq!(t.update(66, None), Status::Lost);
    assert_eq!(t.update(100, seen(10.0, 10.0, 8.0)), Status::Tentative);
    assert_eq!(t.hits(), 1);
}

#[test]
fn a_detection_far_from_the_prediction_starts_a_new_track() {
    let mut t = Tracker::new(TrackConfig::default()).unwrap();
    for i in 0..4 {
        t.update(i * 33, seen(100.0, 100.0, 10.0));
    }
    assert_eq!(t.status(), Status::Confirmed);
    assert_eq!(t.update(133, seen(400.0, 100.0, 10.0)), Status::Tentative);
    assert_eq!(t.estimate().unwrap().x, 400.0);
}

#[test]
fn the_filter_learns_a_constant_velocity() {
    // 300 px/s to the right, 60 px/s down, measured every 33 ms.
    let mut t = Tracker::new(TrackConfig::default()).unwrap();
    for i in 0..60u64 {
        let s = i as f32 * 0.033;
        t.update(i * 33, seen(50.0 + 300.0 * s, 40.0 + 60.0 * s, 30.0));
    }
    let e = t.estimate().unwrap();
    assert!(
        (e.vx - 300.0).abs() < 3.0 && (e.vy - 60.0).abs() < 1.0,
        "{e:?}"
    );
    // The prediction 100 ms ahead is where the object will be.
    let p = t.predict(59 * 33 + 100).unwrap();
    let s = (59.0 * 33.0 + 100.0) / 1000.0;
    assert!((p.x - (50.0 + 300.0 * s)).abs() < 1.0, "{p:?}");
}

#[test]
fn tracker_settings_out_of_range_are_named() {
    for (config, field) in [
        (
            TrackConfig {
                confirm: 0,
                ..TrackConfig::default()
            },
            "confirm",
        ),
        (
            TrackConfig {
                lost_ms: 0,
                ..TrackConfig::default()
            },
            "lost_ms",
        ),
        (
            TrackConfig {
                alpha: 0.0,
                ..TrackConfig::default()
            },
            "alpha",
        ),
        (
            TrackConfig {
                beta: f32::NAN,
                ..TrackConfig::default()
            },
            "beta",
        ),
        (
            TrackConfig {
                margin: 5.0,
                ..TrackConfig::default()
            },
            "margin",
        ),
    ] {
        let err = Tracker::new(config).unwrap_err();
        assert_eq!(err, Error::BadTracking(field));
        assert!(err.to_string().contains(field));
    }
}

proptest! {
    #[test]
    fn the_search_region_holds_the_window_inside_the_frame(
        (fw, fh) in (1usize..=700, 1usize..=500),
        (ww, wh) in (1usize..=300, 1usize..=300),
        (x, y) in (-100.0f32..800.0, -100.0f32..600.0),
        v in -2000.0f32..2000.0,
        dt in 0u64..200,
    ) {
        let mut t = Tracker::new(TrackConfig { confirm: 1, ..TrackConfig::default() }).unwrap();
        t.update(0, seen(x, y, ww as f32));
        t.update(100, seen(x + v * 0.1, y, ww as f32));
        let r = t.region(100 + dt, (ww, wh), (fw, fh));
        prop_assert!(r.x + r.width <= fw && r.y + r.height <= fh, "{:?}", r);
        prop_assert!(r.width >= ww.min(fw) && r.height >= wh.min(fh), "{:?}", r);
        // Where the prediction is inside the frame, the region holds it.
        let p = t.predict(100 + dt).unwrap();
        if p.x >= 0.0 && p.x < fw as f32 && p.y >= 0.0 && p.y < fh as f32 {
            prop_assert!(p.x >= r.x as f32 && p.x <= (r.x + r.width) as f32, "{:?} {:?}", p, r);
        }
    }
}

#[test]
fn the_whole_frame_is_searched_without_a_track_or_after_two_misses() {
    let whole = Rect {
        x: 0,
        y: 0,
        width: 640,
        height: 480,
    };
    let mut t = Tracker::new(TrackConfig::default()).unwrap();
    assert_eq!(t.region(0, (40, 40), (640, 480)), whole);
    for i in 0..3 {
        t.update(i * 33, seen(300.0, 200.0, 40.0));
    }
    let roi = t.region(100, (40, 40), (640, 480));
    // Half the window, half the object (margin 0.5) and 2 px, each side.
    assert_eq!((roi.width, roi.height), (84, 84));
    t.update(100, None);
    assert_ne!(t.region(133, (40, 40), (640, 480)), whole);
    t.update(133, None);
    assert_eq!(t.region(166, (40, 40), (640, 480)), whole);
}

/// The band for `size` coming from `current`, restated: the highest band
/// whose start `size` reaches if that is not below `current`; else the
/// highest band at or below `current` whose start less the hysteresis
/// `size` still reaches.
fn select_ref(bands: &[Band], h: u16, current: usize, size: u16) -> usize {
    let up = bands.iter().rposition(|b| size >= b.from).unwrap();
    if up >= current {
        return up;
    }
    (0..=current)
        .rev()
        .find(|&i| i == 0 || size as u32 >= bands[i].from as u32 * (1000 - h as u32) / 1000)
        .unwrap()
}

fn bands() -> impl Strategy<Value = Vec<Band>> {
    proptest::collection::vec((1u16..300, 0usize..=127, 1u32..=20_000, 0u16..=1000), 1..=8)
        .prop_map(|raw| {
            let mut from = 0u16;
            raw.iter()
                .enumerate()
                .map(|(i, &(step, m, scale, min_fill))| {
                    if i > 0 {
                        from += step;
                    }
                    Band {
                        from,
                        median: 2 * m + 1,
                        scale,
                        min_fill,
                    }
                })
                .collect()
        })
}

proptest! {
    #[test]
    fn schedule_select_equals_reference(
        bands in bands(),
        h in 0u16..1000,
        current in 0usize..8,
        size in 0u16..3000,
    ) {
        let s = Schedule::new(&bands, h).unwrap();
        let current = current.min(bands.len() - 1);
        prop_assert_eq!(s.select(current, size), select_ref(&bands, h, current, size));
    }

    #[test]
    fn a_size_wobbling_on_a_band_edge_switches_once(
        bands in bands(),
        edge in 1usize..8,
        wobble in 1u16..5,
    ) {
        prop_assume!(edge < bands.len() && bands[edge].from > 100);
        let s = Schedule::new(&bands, 100).unwrap();
        let from = bands[edge].from;
        let mut band = edge - 1;
        let mut switches = 0;
        for i in 0..50 {
            let size = if i % 2 == 0 { from } else { from - wobble };
            let next = s.select(band, size);
            switches += usize::from(next != band);
            band = next;
        }
        prop_assert_eq!(switches, 1);
        prop_assert_eq!(band, edge);
    }

    #[test]
    fn the_derived_schedule_is_valid_and_fits_the_frame(
        (fw, fh) in (8usize..=4000, 8usize..=4000),
        (tw, th) in (1usize..=500, 1usize..=500),
    ) {
        let d = Schedule::derived((fw, fh), (tw, th));
        prop_assert!(Schedule::new(d.bands(), d.hysteresis()).is_ok(), "{:?}", d);
        for b in &d.bands()[1..] {
            prop_assert!(tw.max(th) as u64 * b.scale as u64 / 1000 <= fw.min(fh) as u64 + 1);
        }
    }
}

#[test]
fn bad_schedules_say_which_band_and_why() {
    let ok = Band {
        from: 0,
        median: 5,
        scale: 1000,
        min_fill: 100,
    };
    assert!(Schedule::new(&[ok], 0).is_ok());
    let cases = [
        (vec![Band { from: 10, ..ok }], 0, "start at 0"),
        (vec![ok, Band { from: 0, ..ok }], 1, "increasing"),
        (
            vec![
                ok,
                Band {
                    from: 5,
                    median: 4,
                    ..ok
                },
            ],
            1,
            "odd",
        ),
        (
            vec![
                ok,
                Band {
                    from: 5,
                    scale: 0,
                    ..ok
                },
            ],
            1,
            "scale",
        ),
        (
            vec![Band {
                min_fill: 1001,
                ..ok
            }],
            0,
            "min_fill",
        ),
        (vec![], 0, "1 to 8"),
    ];
    for (bands, band, why) in cases {
        let err = Schedule::new(&bands, 100).unwrap_err();
        assert!(
            matches!(err, Error::BadSchedule { band: b, .. } if b == band),
            "{err:?}"
        );
        assert!(err.to_string().contains(why), "{err}");
    }
}

fn pilot(search: Search) -> Pilot {
    Pilot {
        steer: Steer::default(),
        search,
        search_ms: 5000,
    }
}

#[test]
fn the_pilot_steers_on_the_track_and_stops_on_arrival() {
    let mut t = Tracker::new(TrackConfig::default()).unwrap();
    for i in 0..3 {
        t.update(i * 33, seen(50.0, 240.0, 50.0));
    }
    let d = pilot(Search::Spin).decide(&t, 66, 640);
    assert_eq!((d.command, d.reached), (Command::SpinLeft, false));
    for i in 3..6 {
        t.update(i * 33, seen(320.0, 240.0, 50.0));
    }
    // Coasting over a miss still drives.
    t.update(200, None);
    assert_eq!(t.status(), Status::Coasting);
    assert_eq!(
        pilot(Search::Stop).decide(&t, 200, 640).command,
        Command::Forward
    );
    for i in 7..12 {
        t.update(i * 33, seen(320.0, 240.0, 330.0));
    }
    let d = pilot(Search::Spin).decide(&t, 12 * 33, 640);
    assert_eq!((d.command, d.reached), (Command::Stop, true));
}

#[test]
fn without_a_track_the_pilot_spins_towards_the_last_side_then_gives_up() {
    let mut t = Tracker::new(TrackConfig::default()).unwrap();
    // Never seen: spin left from the start, for the search time.
    assert_eq!(
        pilot(Search::Spin).decide(&t, 0, 640).command,
        Command::SpinLeft
    );
    assert_eq!(
        pilot(Search::Spin).decide(&t, 5000, 640).command,
        Command::Stop
    );
    assert_eq!(
        pilot(Search::Stop).decide(&t, 0, 640).command,
        Command::Stop
    );
    // A tentative track: stand still while it is confirmed.
    t.update(6000, seen(600.0, 240.0, 40.0));
    assert_eq!(
        pilot(Search::Spin).decide(&t, 6000, 640).command,
        Command::Stop
    );
    // Lost on the right: spin right.
    t.update(6033, None);
    assert_eq!(t.status(), Status::Lost);
    assert_eq!(
        pilot(Search::Spin).decide(&t, 6100, 640).command,
        Command::SpinRight
    );
}

/// The threshold restated: sort every 8th pixel of every 8th row (starting at
/// 4), take the one at 80 % (rounded up), halve it.
fn auto_ref(data: &[u8], w: usize, h: usize) -> u8 {
    let mut samples: Vec<u8> = (4..h)
        .step_by(8)
        .flat_map(|y| (4..w).step_by(8).map(move |x| data[y * w + x]))
        .collect();
    if samples.is_empty() {
        samples.push(data[(h / 2) * w + w / 2]);
    }
    samples.sort_unstable();
    let rank = (samples.len() * 8).div_ceil(10);
    let t = (samples[rank - 1] as u32 / 2).clamp(1, 255);
    (256 - t) as u8
}

proptest! {
    #[test]
    fn auto_bright_equals_reference((w, h) in (1usize..=90, 1usize..=70), seed in any::<u64>(), level in any::<u8>()) {
        let mut rng = reference::Rng::new(seed);
        let data: Vec<u8> = (0..w * h).map(|_| level.saturating_add(rng.below(40) as u8)).collect();
        let frame = FrameRef::packed(&data, w, h).unwrap();
        prop_assert_eq!(auto_bright(&frame), auto_ref(&data, w, h));
    }
}

#[test]
fn auto_bright_follows_the_lighting() {
    // A background at 200 makes pixels below 100 dark; at 80, below 40.
    for (background, dark_below) in [(200u8, 100u32), (80, 40), (0, 1), (255, 127)] {
        let data = vec![background; 64 * 48];
        let bright = auto_bright(&FrameRef::packed(&data, 64, 48).unwrap());
        assert_eq!(256 - bright as u32, dark_below, "background {background}");
    }
}
