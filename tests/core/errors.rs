//! Bad arguments give errors naming what is wrong, never panics.

use homing_core::{
    fused, majority, median, scan, to_gray, Config, Detector, Error, FrameMut, FrameRef, Mask,
    Mode, PackedFrame, PixelFormat, Scan, Span, Target, TargetRef,
};

/// The scan parameters for `target` with everything else at its simplest.
fn params(target: TargetRef<'_>) -> Scan<'_> {
    Scan {
        bright: 1,
        target,
        min_count: 0,
        mode: Mode::Best,
    }
}

#[test]
fn views_reject_bad_dimensions() {
    let buf = [0u8; 12];
    assert_eq!(
        FrameRef::new(&buf, 0, 3, 4).unwrap_err(),
        Error::ZeroSize {
            width: 0,
            height: 3
        }
    );
    assert_eq!(
        FrameRef::new(&buf, 4, 3, 3).unwrap_err(),
        Error::StrideTooSmall { stride: 3, min: 4 }
    );
    assert_eq!(
        FrameRef::new(&buf, 4, 4, 4).unwrap_err(),
        Error::BufferTooSmall {
            needed: 16,
            got: 12
        }
    );
    assert_eq!(
        FrameRef::new(&buf, usize::MAX, 2, usize::MAX).unwrap_err(),
        Error::TooLarge
    );
    // The last row need not be a full stride.
    assert!(FrameRef::new(&buf, 2, 3, 5).is_ok());
    assert_eq!(
        PackedFrame::new(&buf, 3, 2, 6, PixelFormat::Rgb24).unwrap_err(),
        Error::StrideTooSmall { stride: 6, min: 9 }
    );
}

#[test]
fn routines_reject_bad_arguments() {
    let src_buf = [9u8; 16];
    let src = FrameRef::packed(&src_buf, 4, 4).unwrap();
    let mut out = [0u8; 16];
    let mut small = [0u8; 9];
    let mut scratch = vec![0u8; homing_core::median::scratch_len(4, 255)];
    for k in [0, 2, 256, 257] {
        let mut dst = FrameMut::packed(&mut out, 4, 4).unwrap();
        assert_eq!(
            median(&src, &mut dst, k, &mut scratch).unwrap_err(),
            Error::BadKernel(k)
        );
    }
    let mut dst = FrameMut::packed(&mut small, 3, 3).unwrap();
    assert_eq!(
        median(&src, &mut dst, 3, &mut scratch).unwrap_err(),
        Error::SizeMismatch {
            src: (4, 4),
            dst: (3, 3)
        }
    );
    let mut dst = FrameMut::packed(&mut out, 4, 4).unwrap();
    assert!(matches!(
        median(&src, &mut dst, 9, &mut [0u8; 10]),
        Err(Error::ScratchTooSmall { .. })
    ));
    let mut sums = vec![0u32; 3];
    assert!(matches!(
        majority(&src, &mut dst, 3, 100, &mut sums),
        Err(Error::ScratchTooSmall { .. })
    ));
    let rgb = PackedFrame::new(&src_buf[..12], 2, 2, 6, PixelFormat::Rgb24).unwrap();
    assert!(matches!(
        to_gray(&rgb, &mut dst),
        Err(Error::SizeMismatch { .. })
    ));

    let mut sums = vec![0u32; fused::scratch_len(4)];
    let big = Target::Box {
        width: 5,
        height: 2,
    };
    assert_eq!(
        scan(&src, &params(big), &mut sums).unwrap_err(),
        Error::WindowTooLarge {
            window: (5, 2),
            frame: (4, 4)
        }
    );
    let empty = TargetRef::Box {
        width: 0,
        height: 2,
    };
    assert_eq!(
        scan(&src, &params(empty), &mut sums).unwrap_err(),
        Error::EmptyWindow
    );
    let blank = FrameRef::packed(&[0u8; 4], 2, 2).unwrap();
    assert_eq!(
        Mask::from_frame(&blank, &mut [][..]).unwrap_err(),
        Error::EmptyWindow
    );
    let dot = FrameRef::packed(&[0, 255, 255, 0], 2, 2).unwrap();
    assert_eq!(
        Mask::from_frame(&dot, &mut [][..]).unwrap_err(),
        Error::ScratchTooSmall { needed: 2, got: 0 }
    );
}

#[test]
fn detector_checks_its_storage_config_and_target_once() {
    let target = || Target::<&[Span]>::Box {
        width: 2,
        height: 2,
    };
    let mut binary = vec![0u8; Detector::binary_len(4, 4)];
    let mut sums = vec![0u32; Detector::sums_len(4)];
    let config = Config::default();
    assert_eq!(
        Detector::new(&mut binary[..15], &mut sums, (4, 4), config, target()).unwrap_err(),
        Error::BufferTooSmall {
            needed: 16,
            got: 15
        }
    );
    assert!(matches!(
        Detector::new(&mut binary, &mut [][..], (4, 4), config, target()).unwrap_err(),
        Error::ScratchTooSmall { got: 0, .. }
    ));
    let bad = Config {
        median: 4,
        ..config
    };
    assert_eq!(
        Detector::new(&mut binary, &mut sums, (4, 4), bad, target()).unwrap_err(),
        Error::BadKernel(4)
    );
    let wide = TargetRef::Box {
        width: 5,
        height: 1,
    };
    assert_eq!(
        Detector::new(&mut binary, &mut sums, (4, 4), config, wide).unwrap_err(),
        Error::WindowTooLarge {
            window: (5, 1),
            frame: (4, 4)
        }
    );
    let mut det = Detector::new(&mut binary, &mut sums, (4, 4), config, target()).unwrap();
    // Per frame only the frame's size can be wrong: larger than the storage,
    // or smaller than the target. (A white frame: no dark object.)
    let buf = [255u8; 25];
    let frame = FrameRef::packed(&buf, 5, 5).unwrap();
    assert!(matches!(
        det.detect(&frame),
        Err(Error::SizeMismatch { .. })
    ));
    let frame = FrameRef::packed(&buf[..4], 4, 1).unwrap();
    assert_eq!(
        det.detect(&frame).unwrap_err(),
        Error::WindowTooLarge {
            window: (2, 2),
            frame: (4, 1)
        }
    );
    let frame = FrameRef::packed(&buf[..16], 4, 4).unwrap();
    assert_eq!(det.detect(&frame), Ok(None));
    // Every error has a message a person can act on.
    assert!(Error::BadKernel(4)
        .to_string()
        .contains("odd number from 1 to 255"));
}

#[test]
fn steering_rejects_bad_bands() {
    use homing_core::Steer;
    for (dead, spin, arrive) in [(200, 100, 500), (100, 501, 500), (0, 0, 0), (0, 0, 1001)] {
        let err = Steer::new(dead, spin, arrive).unwrap_err();
        assert_eq!(
            err,
            Error::BadSteering {
                dead_band: dead,
                spin_band: spin,
                arrive_width: arrive
            }
        );
        assert!(err.to_string().contains("dead band <= spin band <= 500"));
    }
    assert!(Steer::new(0, 500, 1000).is_ok());
}
