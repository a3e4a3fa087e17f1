//! `homing filter`: the full median (and negation) on one image file.

use crate::args::FilterArgs;
use crate::error::CliError;
use crate::load;
use homing_core::{median, negate_in_place, FrameMut};

/// Filters `a.input` into `a.output`.
pub fn run(a: &FilterArgs) -> Result<(), CliError> {
    let k = load::kernel(a.median)?;
    let img = load::gray(&a.input)?;
    let (w, h) = (img.width, img.height);
    let mut out = vec![0u8; w * h];
    let mut scratch = vec![0u8; homing_core::median::scratch_len(w, k)];
    let mut dst = FrameMut::packed(&mut out, w, h).map_err(|e| CliError::Runtime(e.to_string()))?;
    median(&img.frame(), &mut dst, k, &mut scratch)
        .map_err(|e| CliError::Runtime(e.to_string()))?;
    if a.negate {
        negate_in_place(&mut dst);
    }
    load::save_gray(&a.output, w, h, &out)
}
