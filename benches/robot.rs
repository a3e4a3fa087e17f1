//! The robot loop's processing per 640×480 frame (search, tracking, filter
//! schedule, steering; not rendering or capture), on frames of the
//! simulator's default scenario: a full-frame search with the seven angles
//! (no track yet), and the tracked steady state (a region around the
//! prediction, three angles). The fused front end on the whole frame
//! (median → negate → threshold, k = 11) is timed alongside as the
//! baseline the full search is built on.
//!
//!     cargo bench --bench robot

use criterion::{criterion_main, Criterion};

mod common;
use homing_capture::FrameSource;
use homing_core::{majority, FrameMut, FrameRef};
use homing_robot::sim::{Scenario, Sim};
use homing_robot::{Pipeline, RobotConfig};
use std::hint::black_box;

/// The default scenario's view with the robot `metres` closer than its start.
fn view(metres: f64) -> (Vec<u8>, usize, usize) {
    let mut s = Scenario::built_in("straight").unwrap();
    s.robot.x += metres;
    let mut camera = Sim::new(s).unwrap().camera();
    let mut buf = Vec::new();
    let info = camera.next_frame(&mut buf).unwrap().info;
    (buf, info.width, info.height)
}

fn stages(c: &mut Criterion) {
    let config = RobotConfig::default();
    for (name, metres) in [("far", 0.0), ("near", 1.5)] {
        let (buf, w, h) = view(metres);
        let frame = FrameRef::packed(&buf[..w * h], w, h).unwrap();
        let mut p = Pipeline::new(&config, None, (w, h)).unwrap();
        c.bench_function(&format!("loop/full-search-7-angles/{name}"), |b| {
            b.iter(|| {
                p.reset().unwrap();
                black_box(p.process(&frame, 0).unwrap())
            })
        });
        // Confirm a track, then time the steady state on the same view.
        let mut t = 0;
        for _ in 0..20 {
            p.process(&frame, t).unwrap();
            t += 33;
        }
        c.bench_function(&format!("loop/tracking/{name}"), |b| {
            b.iter(|| {
                t += 33;
                black_box(p.process(&frame, t).unwrap())
            })
        });
    }
    let (buf, w, h) = view(0.0);
    let frame = FrameRef::packed(&buf[..w * h], w, h).unwrap();
    let mut out = vec![0u8; w * h];
    let mut sums = vec![0u32; homing_core::fused::scratch_len(w)];
    c.bench_function("loop/baseline-majority-k11", |b| {
        b.iter(|| {
            let mut dst = FrameMut::packed(&mut out, w, h).unwrap();
            majority(&frame, &mut dst, 11, 160, &mut sums).unwrap();
            black_box(&out);
        })
    });
}

// What `criterion_group!` would generate, written out: the macro's function is
// an undocumented `pub fn`, which the workspace's `missing_docs` lint refuses.
/// The benches, with the settings they share.
fn benches() {
    stages(&mut common::criterion());
}

criterion_main!(benches);
