//! `homing devices`: the V4L2 cameras and what each offers.

use homing_capture::camera::{list_devices, FrameSize};
use serde_json::json;

use crate::args::DevicesArgs;
use crate::error::CliError;

/// Lists every `/dev/video*` that opens.
pub fn run(a: &DevicesArgs) -> Result<(), CliError> {
    let devices = list_devices();
    if devices.is_empty() && !a.json {
        say!("no V4L2 devices (/dev/video*) here");
    }
    for d in devices {
        if a.json {
            let formats: Vec<_> = d
                .formats
                .iter()
                .map(|f| {
                    json!({
                        "fourcc": String::from_utf8_lossy(&f.fourcc),
                        "description": f.description,
                        "sizes": f.sizes.iter().map(|size| json!({"size": size.to_string(), "fps": rates(size)})).collect::<Vec<_>>(),
                    })
                })
                .collect();
            say!(
                "{}",
                json!({"path": d.path, "card": d.card, "driver": d.driver, "bus": d.bus, "formats": formats})
            );
            continue;
        }
        say!(
            "{}: {} (driver {}, {})",
            d.path.display(),
            d.card,
            d.driver,
            d.bus
        );
        if d.formats.is_empty() {
            say!("  no video capture formats (a metadata or output node)");
        }
        for f in &d.formats {
            say!(
                "  {} ({})",
                String::from_utf8_lossy(&f.fourcc),
                f.description
            );
            for size in &f.sizes {
                if size.intervals().is_empty() {
                    say!("    {size}");
                } else {
                    say!("    {size} at {} fps", rates(size).join(", "));
                }
            }
        }
    }
    Ok(())
}

/// The frame rates of `size` as text: `"30"`, `"15-30"`.
fn rates(size: &FrameSize) -> Vec<String> {
    size.intervals().iter().map(ToString::to_string).collect()
}
