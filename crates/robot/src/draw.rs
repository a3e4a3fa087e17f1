//! Annotated frames: what the robot saw and what it made of it.

use homing_core::{Command, FrameRef, Mask, Rect, Span};
use image::{Rgb, RgbImage};

use crate::font;
use crate::pipeline::Outcome;

const WINDOW: Rgb<u8> = Rgb([0, 200, 0]);
const BBOX: Rgb<u8> = Rgb([230, 0, 0]);
const CENTROID: Rgb<u8> = Rgb([255, 200, 0]);
const TRACK: Rgb<u8> = Rgb([0, 200, 255]);
const REGION: Rgb<u8> = Rgb([120, 120, 255]);
const PREDICTED: Rgb<u8> = Rgb([255, 0, 255]);
const TEXT: Rgb<u8> = Rgb([255, 255, 255]);

/// How far ahead [`label`] draws the track's prediction, seconds.
pub const LOOKAHEAD_S: f32 = 0.2;

/// The frame in colour with the searched region (blue), the found mask's
/// outline at its angle (green), the bright pixels' bounding box (red), the
/// centroid (yellow cross) and the track's estimate (cyan cross).
pub fn annotate(
    frame: &FrameRef<'_>,
    outcome: &Outcome,
    mask: Option<&Mask<Vec<Span>>>,
) -> RgbImage {
    let mut img = RgbImage::from_fn(frame.width() as u32, frame.height() as u32, |x, y| {
        let v = frame.get(x as usize, y as usize);
        Rgb([v, v, v])
    });
    if outcome.region.width < frame.width() || outcome.region.height < frame.height() {
        outline(&mut img, outcome.region, REGION);
    }
    if let Some(found) = outcome.found {
        let d = found.detection;
        match mask {
            Some(m) => mask_outline(&mut img, m, d.window.x, d.window.y, outcome.factor),
            None => outline(&mut img, d.window, WINDOW),
        }
        outline(&mut img, d.bbox, BBOX);
        cross(&mut img, d.centroid_x, d.centroid_y, CENTROID);
    }
    if let Some(t) = outcome.track {
        cross(&mut img, t.x, t.y, TRACK);
    }
    img
}

/// What the live view adds to [`annotate`]: where the track will be
/// [`LOOKAHEAD_S`] from now (a magenta line from its estimate), and a status
/// line on black at the top left: the median size k, the command and the
/// track's state (confirmed, tentative, ...).
pub fn label(img: &mut RgbImage, outcome: &Outcome, command: Command) {
    if let Some(t) = outcome.track {
        let (dx, dy) = (t.vx * LOOKAHEAD_S, t.vy * LOOKAHEAD_S);
        let steps = dx.abs().max(dy.abs()).ceil().max(1.0) as i64;
        for i in 0..=steps {
            let f = i as f32 / steps as f32;
            let (x, y) = ((t.x + dx * f).round() as i64, (t.y + dy * f).round() as i64);
            put(img, x, y, PREDICTED);
        }
        cross(img, t.x + dx, t.y + dy, PREDICTED);
    }
    let line = format!(
        "K{} {} {}",
        outcome.median,
        command.name(),
        outcome.status.name()
    );
    let scale = if img.width() >= 240 { 2 } else { 1 };
    let (w, h) = (
        (line.chars().count() as u32 * font::ADVANCE + 2) * scale,
        (font::LINE + 1) * scale,
    );
    for y in 0..h.min(img.height()) {
        for x in 0..w.min(img.width()) {
            img.put_pixel(x, y, Rgb([0, 0, 0]));
        }
    }
    font::text(img, 2 * scale, 2 * scale, scale, &line, TEXT);
}

/// A cross of 9×9 pixels at (`x`, `y`).
pub fn cross(img: &mut RgbImage, x: f32, y: f32, colour: Rgb<u8>) {
    let (cx, cy) = (x.round() as i64, y.round() as i64);
    for t in -4..=4 {
        put(img, cx + t, cy, colour);
        put(img, cx, cy + t, colour);
    }
}

/// The outline of `r`.
pub fn outline(img: &mut RgbImage, r: Rect, colour: Rgb<u8>) {
    let (x0, y0) = (r.x as i64, r.y as i64);
    let (x1, y1) = (x0 + r.width as i64 - 1, y0 + r.height as i64 - 1);
    for x in x0..=x1 {
        put(img, x, y0, colour);
        put(img, x, y1, colour);
    }
    for y in y0..=y1 {
        put(img, x0, y, colour);
        put(img, x1, y, colour);
    }
}

/// The edge pixels of `mask` placed with its corner at (`x`, `y`), each
/// drawn `scale` × `scale` (a mask of a shrunk band).
fn mask_outline(img: &mut RgbImage, mask: &Mask<Vec<Span>>, x: usize, y: usize, scale: usize) {
    let (w, h) = (mask.width(), mask.height());
    let mut set = vec![false; w * h];
    for s in mask.spans() {
        set[s.y * w + s.x0..s.y * w + s.x1].fill(true);
    }
    let on = |mx: i64, my: i64| {
        mx >= 0
            && my >= 0
            && (mx as usize) < w
            && (my as usize) < h
            && set[my as usize * w + mx as usize]
    };
    for my in 0..h as i64 {
        for mx in 0..w as i64 {
            let edge = on(mx, my)
                && !(on(mx - 1, my) && on(mx + 1, my) && on(mx, my - 1) && on(mx, my + 1));
            if edge {
                let s = scale as i64;
                for (dx, dy) in (0..s).flat_map(|dx| (0..s).map(move |dy| (dx, dy))) {
                    put(img, x as i64 + mx * s + dx, y as i64 + my * s + dy, WINDOW);
                }
            }
        }
    }
}

fn put(img: &mut RgbImage, x: i64, y: i64, colour: Rgb<u8>) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, colour);
    }
}
