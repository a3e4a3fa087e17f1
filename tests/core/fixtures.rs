//! The detector on the shipped scene fixtures: the object is found at its known
//! centroid (201, 137) within 1 px in `best` mode (within half the radius in
//! `first` mode), with a box and with a mask, from PNG and JPEG; the scene
//! without the object reports none.

use homing_core::{
    mask, Config, Detector, FrameRef, Mask, MinCount, Mode, Span, Target, TargetRef,
};

fn gray(name: &str) -> (Vec<u8>, usize, usize) {
    let path = format!("{}/fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
    let img = image::open(&path).unwrap().into_luma8();
    let (w, h) = (img.width() as usize, img.height() as usize);
    (img.into_raw(), w, h)
}

fn detect(name: &str, target: TargetRef<'_>, config: Config) -> Option<homing_core::Detection> {
    let (data, w, h) = gray(name);
    let binary = vec![0u8; Detector::binary_len(w, h)];
    let sums = vec![0u32; Detector::sums_len(w)];
    let mut det = Detector::new(binary, sums, (w, h), config, target).unwrap();
    det.detect(&FrameRef::packed(&data, w, h).unwrap()).unwrap()
}

const BOX: TargetRef<'static> = Target::Box {
    width: 41,
    height: 41,
};

#[test]
fn finds_the_object_at_its_centroid() {
    let (mask_data, mw, mh) = gray("disc37.png");
    let mask_frame = FrameRef::packed(&mask_data, mw, mh).unwrap();
    let spans = vec![Span::default(); mask::spans_needed(&mask_frame)];
    let mask = Mask::from_frame(&mask_frame, spans).unwrap();
    for name in ["target.png", "target.jpg"] {
        for k in [3, 5, 7, 11] {
            for mode in [Mode::First, Mode::Best] {
                for target in [BOX, Target::Mask(mask.view())] {
                    let config = Config {
                        median: k,
                        mode,
                        ..Config::default()
                    };
                    let d = detect(name, target, config).unwrap_or_else(|| panic!("{name} k={k}"));
                    // `best` centres the window on the object; `first` stops at the
                    // first window over the threshold, which may cut the object.
                    let tolerance = if mode == Mode::Best { 1.0 } else { 9.0 };
                    let (dx, dy) = (d.centroid_x - 201.0, d.centroid_y - 137.0);
                    let msg = format!("{name} k={k} {mode:?}: {d:?}");
                    assert!(dx.abs() <= tolerance && dy.abs() <= tolerance, "{msg}");
                }
            }
        }
    }
}

#[test]
fn reports_nothing_without_the_object() {
    for k in [3, 5, 11] {
        let config = Config {
            median: k,
            mode: Mode::First,
            ..Config::default()
        };
        assert_eq!(detect("empty.png", BOX, config), None);
    }
}

#[test]
fn noise_alone_fools_an_unfiltered_detector_less_than_the_object() {
    // Without the median the salt-and-pepper noise is counted too; the object
    // is still the best window, but the count near the noise floor is higher.
    let config = Config {
        median: 1,
        min_count: MinCount::Pixels(0),
        ..Config::default()
    };
    let with = detect("target.png", BOX, config).unwrap();
    let without = detect("empty.png", BOX, config).unwrap();
    assert!(with.count > 2 * without.count, "{with:?} vs {without:?}");
}
