//! The robot config file (TOML): one section per part of the robot.

use std::path::Path;

use homing_drive::MotorsConfig;
use serde::Deserialize;

use crate::error::CliError;

/// The whole config file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// `[motors]`: the drive backend and its wiring.
    pub motors: MotorsConfig,
}

/// Reads and checks the config file at `path`; errors name the file and the line.
pub fn load(path: &Path) -> Result<Config, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::Runtime(format!("{}: cannot read config: {e}", path.display())))?;
    toml::from_str(&text).map_err(|e| {
        CliError::Usage(format!(
            "{}: bad config: {}",
            path.display(),
            e.to_string().trim_end()
        ))
    })
}
