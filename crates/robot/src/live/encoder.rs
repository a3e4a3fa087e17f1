//! The encoder thread: the frame slot → annotations → JPEG.

use std::mem;
use std::sync::Arc;

use homing_capture::jpeg::encode_rgb;
use homing_core::{Command, FrameRef};
use image::{Rgb, RgbImage};

use super::shared::{lock, Shared};
use crate::draw::{annotate, label};
use crate::pipeline::Outcome;
use crate::target::Masks;

/// The encoder's nice value: on a single-core board the loop comes first.
const NICE: i32 = 10;

/// Encodes each frame put in the slot, for ever, at a lower priority than
/// the loop.
pub(super) fn run(shared: &Shared, quality: u8) {
    lower_priority();
    let (mut pixels, mut seen) = (Vec::new(), 0);
    loop {
        let (w, h, outcome, command, masks) = {
            let mut slot = lock(&shared.slot);
            while slot.seq == seen {
                slot = shared
                    .fresh
                    .wait(slot)
                    .unwrap_or_else(std::sync::PoisonError::into_inner);
            }
            seen = slot.seq;
            mem::swap(&mut slot.pixels, &mut pixels);
            (
                slot.width,
                slot.height,
                slot.outcome,
                slot.command,
                slot.masks.clone(),
            )
        };
        let Some(frame) = pixels
            .get(..w * h)
            .and_then(|p| FrameRef::packed(p, w, h).ok())
        else {
            continue;
        };
        let Some(jpeg) = render(&frame, outcome, command, masks.as_deref(), quality) else {
            continue;
        };
        let mut latest = lock(&shared.latest);
        latest.seq += 1;
        latest.jpeg = Some(Arc::new(jpeg));
        drop(latest);
        shared.encoded.notify_all();
    }
}

/// The annotated frame as a JPEG (`None` if the frame is too large for one).
pub(super) fn render(
    frame: &FrameRef<'_>,
    outcome: Option<Outcome>,
    command: Command,
    masks: Option<&Masks>,
    quality: u8,
) -> Option<Vec<u8>> {
    let (w, h) = (frame.width(), frame.height());
    let img = match outcome {
        Some(o) => {
            let mask = o
                .found
                .and_then(|f| masks.and_then(|m| m.band(o.band).get(f.mask)));
            let mut img = annotate(frame, &o, mask);
            label(&mut img, &o, command);
            img
        }
        None => RgbImage::from_fn(w as u32, h as u32, |x, y| {
            let v = frame.get(x as usize, y as usize);
            Rgb([v, v, v])
        }),
    };
    let mut jpeg = Vec::with_capacity(w * h / 4);
    encode_rgb(img.as_raw(), w, h, quality, &mut jpeg).ok()?;
    Some(jpeg)
}

/// Gives this thread the nice value [`NICE`] (best effort: a failure leaves
/// it at the loop's priority).
#[allow(unsafe_code, reason = "setpriority(2), a libc call")]
fn lower_priority() {
    // SAFETY: setpriority takes plain integers and touches no memory; on
    // Linux, PRIO_PROCESS with who = 0 is the calling thread alone.
    let _ = unsafe { libc::setpriority(libc::PRIO_PROCESS, 0, NICE) };
}
