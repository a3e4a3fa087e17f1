//! The values in effect, written out as a config file (`homing config check`).

use std::fmt::Write;

use homing_core::Schedule;
use homing_drive::config::Backend;
use homing_drive::wiring::{Line, WheelLines};

use super::{ConfigError, RobotConfig, SearchSection};
use crate::target::Shape;

impl RobotConfig {
    /// Every value in effect as TOML, defaults and the derived filter
    /// schedule (for `[camera]`'s frame size) included; reads the mask image
    /// to know the target's size.
    pub fn effective(&self) -> Result<String, ConfigError> {
        let c = &self.camera;
        let frame = (c.width as usize, c.height as usize);
        let (target, about) = match (&self.target.mask, self.window()) {
            (Some(path), _) => {
                let shape = Shape::load(path)?;
                let size = (shape.width, shape.height);
                (size, format!("the {}x{} mask", size.0, size.1))
            }
            (None, Some(size)) => (size, format!("a {}x{} window", size.0, size.1)),
            (None, None) => {
                let side = frame.0.div_ceil(16).max(1);
                (
                    (side, side),
                    format!("the default {side}x{side} window (1/16 of the frame width)"),
                )
            }
        };
        let mut s = String::new();
        // Writing into a String cannot fail.
        let _ = self.write(&mut s, frame, target, &about);
        Ok(s)
    }

    fn write(
        &self,
        s: &mut String,
        frame: (usize, usize),
        target: (usize, usize),
        about: &str,
    ) -> std::fmt::Result {
        let c = &self.camera;
        let list = |v: &[String]| {
            v.iter()
                .map(|f| format!("{f:?}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        writeln!(s, "[camera]")?;
        writeln!(s, "device = {:?}", c.device)?;
        writeln!(
            s,
            "width = {}\nheight = {}\nfps = {}",
            c.width, c.height, c.fps
        )?;
        writeln!(s, "formats = [{}]", list(&c.formats))?;
        writeln!(s, "timeout_ms = {}\nbuffers = {}", c.timeout_ms, c.buffers)?;
        let d = &self.detect;
        writeln!(
            s,
            "\n[detect]\nbright = {}\nhysteresis = {}",
            d.bright, d.hysteresis
        )?;
        let bands = self.bands();
        let schedule = if bands.is_empty() {
            writeln!(
                s,
                "# No bands given: derived for {}x{} frames and {about}.",
                frame.0, frame.1
            )?;
            Schedule::derived(frame, target)
        } else {
            Schedule::new(&bands, d.hysteresis).unwrap_or_else(|_| Schedule::derived(frame, target))
        };
        for b in schedule.bands() {
            let (w, h) = (
                target.0 as u64 * b.scale as u64 / 1000,
                target.1 as u64 * b.scale as u64 / 1000,
            );
            writeln!(s, "[[detect.band]]  # window about {w}x{h} before tilting")?;
            writeln!(
                s,
                "from = {}\nmedian = {}\nscale = {}\nmin_fill = {}",
                b.from, b.median, b.scale, b.min_fill
            )?;
        }
        let t = &self.target;
        writeln!(s, "\n[target]")?;
        match &t.mask {
            Some(path) => writeln!(s, "mask = {:?}", path.display().to_string())?,
            None => writeln!(s, "window = \"{}x{}\"", target.0, target.1)?,
        }
        let angles: Vec<String> = t.angles.iter().map(i32::to_string).collect();
        writeln!(s, "angles = [{}]\nnear = {}", angles.join(", "), t.near)?;
        let k = &self.track;
        writeln!(s, "\n[track]")?;
        writeln!(
            s,
            "confirm = {}\nfull_frame_after = {}\nlost_ms = {}",
            k.confirm, k.full_frame_after, k.lost_ms
        )?;
        writeln!(
            s,
            "alpha = {}\nbeta = {}\nmargin = {}",
            k.alpha, k.beta, k.margin
        )?;
        let search = match k.search {
            SearchSection::Spin => "spin",
            SearchSection::Stop => "stop",
        };
        writeln!(s, "search = {search:?}\nsearch_ms = {}", k.search_ms)?;
        let st = &self.steer;
        writeln!(s, "\n[steer]")?;
        writeln!(
            s,
            "dead_band = {}\nspin_band = {}\narrive_width = {}",
            st.dead_band, st.spin_band, st.arrive_width
        )?;
        match &self.motors {
            None => writeln!(
                s,
                "\n# No [motors]: `homing run` drives the dry-run backend."
            )?,
            Some(m) => {
                let backend = match m.backend {
                    Backend::Gpio => "gpio",
                    Backend::DryRun => "dry-run",
                };
                writeln!(
                    s,
                    "\n[motors]\nbackend = {backend:?}\nchip = {:?}\ndeadman_ms = {}",
                    m.chip, m.deadman_ms
                )?;
                writeln!(s, "left = {}\nright = {}", wheel(&m.left), wheel(&m.right))?;
            }
        }
        Ok(())
    }
}

/// A wheel's lines as an inline table.
fn wheel(w: &WheelLines) -> String {
    let line = |l: &Line| match l.active_low {
        false => l.offset.to_string(),
        true => format!("{{ offset = {}, active_low = true }}", l.offset),
    };
    let mut s = format!(
        "{{ forward = {}, back = {}",
        line(&w.forward),
        line(&w.back)
    );
    if let Some(e) = &w.enable {
        s += &format!(", enable = {}", line(e));
    }
    s + " }"
}
