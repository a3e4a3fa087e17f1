//! The top-down map of a run: room, object, distractors and the robot's trail.

use image::{Rgb, RgbImage};

use crate::sim::{Pose, World};

/// What the map shows, copied out of the world (so that drawing it holds
/// no lock on the world).
#[derive(Debug, Clone, PartialEq)]
pub struct Map {
    /// The room: x0, y0, x1, y1, metres.
    pub room: (f64, f64, f64, f64),
    /// The distractors: x, y, radius, metres.
    pub distractors: Vec<(f64, f64, f64)>,
    /// The object's centre, metres.
    pub object: (f64, f64),
    /// The object's radius, metres.
    pub object_radius: f64,
    /// The robot's trail, metres.
    pub trail: Vec<(f32, f32)>,
    /// The robot now.
    pub pose: Pose,
}

impl Map {
    /// The map of `world` as it is now.
    pub fn of(world: &World) -> Map {
        Map {
            room: world.room(),
            distractors: world.distractors().collect(),
            object: world.object(),
            object_radius: world.object_radius(),
            trail: world.trail().points().to_vec(),
            pose: world.pose(),
        }
    }
}

/// Pixels per metre of the map, at most; large rooms get fewer.
const PER_METRE: f64 = 60.0;
/// The map's largest side, pixels.
const MAX_SIDE: f64 = 900.0;

/// The map of `world` as it is now: floor light gray, distractors mid gray,
/// the object black, the trail blue from the start (green) to the robot
/// (red, with a heading tick).
pub fn trajectory(world: &World) -> RgbImage {
    draw(&Map::of(world))
}

/// [`trajectory`] of a copied-out map.
pub fn draw(map: &Map) -> RgbImage {
    let (x0, y0, x1, y1) = map.room;
    let scale = PER_METRE.min(MAX_SIDE / (x1 - x0).max(y1 - y0));
    let (w, h) = (
        ((x1 - x0) * scale) as u32 + 1,
        ((y1 - y0) * scale) as u32 + 1,
    );
    let mut img = RgbImage::from_pixel(w, h, Rgb([225, 225, 225]));
    // +y is up on the map.
    let to_px = |x: f64, y: f64| ((x - x0) * scale, (y1 - y) * scale);
    let disc = |img: &mut RgbImage, (cx, cy): (f64, f64), r: f64, colour: Rgb<u8>| {
        let r = r.max(1.5);
        for y in (cy - r).floor() as i64..=(cy + r).ceil() as i64 {
            for x in (cx - r).floor() as i64..=(cx + r).ceil() as i64 {
                let inside = ((x as f64 - cx).powi(2) + (y as f64 - cy).powi(2)) <= r * r;
                if inside && x >= 0 && y >= 0 && (x as u32) < w && (y as u32) < h {
                    img.put_pixel(x as u32, y as u32, colour);
                }
            }
        }
    };
    for &(x, y, r) in &map.distractors {
        disc(&mut img, to_px(x, y), r * scale, Rgb([130, 130, 130]));
    }
    let (ox, oy) = map.object;
    disc(
        &mut img,
        to_px(ox, oy),
        map.object_radius * scale,
        Rgb([20, 20, 20]),
    );
    let points = &map.trail;
    for pair in points.windows(2) {
        let (a, b) = (
            to_px(pair[0].0 as f64, pair[0].1 as f64),
            to_px(pair[1].0 as f64, pair[1].1 as f64),
        );
        let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1);
        for i in 0..=steps {
            let t = i as f64 / steps as f64;
            disc(
                &mut img,
                (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t),
                1.5,
                Rgb([30, 90, 220]),
            );
        }
    }
    if let Some(&(sx, sy)) = points.first() {
        disc(
            &mut img,
            to_px(sx as f64, sy as f64),
            4.0,
            Rgb([20, 170, 40]),
        );
    }
    let pose = map.pose;
    let at = to_px(pose.x, pose.y);
    disc(&mut img, at, 5.0, Rgb([220, 30, 30]));
    for i in 0..12 {
        let d = i as f64;
        disc(
            &mut img,
            (at.0 + d * pose.heading.cos(), at.1 - d * pose.heading.sin()),
            1.5,
            Rgb([220, 30, 30]),
        );
    }
    img
}
