//! The robot config file on the command line: loading it with the flags
//! that override it, and `homing config check`.

use std::path::Path;

use homing_robot::config::{Overrides, RobotConfig};
use homing_robot::ConfigError;

use crate::args::{ConfigCheckArgs, TuneArgs};
use crate::error::CliError;

impl From<ConfigError> for CliError {
    fn from(e: ConfigError) -> Self {
        if e.unreadable {
            CliError::Runtime(e.to_string())
        } else {
            CliError::Usage(e.to_string())
        }
    }
}

/// The config at `path` (the defaults without one), with `tune`'s flags applied.
pub fn load(path: Option<&Path>, tune: &TuneArgs) -> Result<RobotConfig, CliError> {
    let mut config = match path {
        Some(p) => RobotConfig::load(p)?,
        None => RobotConfig::default(),
    };
    config.apply(&Overrides {
        median: tune.median,
        bright: tune.bright,
        window: tune.window.clone(),
        mask: tune.mask.clone(),
        min_count: tune.min_count,
        angles: tune.angles.clone(),
    })?;
    Ok(config)
}

/// `homing config check FILE`: the values in effect, as a config file.
pub fn check(a: &ConfigCheckArgs) -> Result<(), CliError> {
    let config = RobotConfig::load(&a.file)?;
    let text = config.effective().map_err(CliError::from)?;
    say!("# {}: valid. The values in effect:", a.file.display());
    say!("{}", text.trim_end());
    Ok(())
}
