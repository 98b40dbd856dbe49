//! `logger.*`: what the suite's logger records and where.

use crate::params::ParamError;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LoggerParams {
    /// Directory under which each run gets its own run directory.
    pub directory: String,
    /// Further topics to record besides the suite's (`name:type`, type as `pkg/msg/Type`).
    pub extra_topics: Vec<String>,
}

impl Default for LoggerParams {
    fn default() -> Self {
        LoggerParams { directory: "runs".into(), extra_topics: Vec::new() }
    }
}

impl LoggerParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        if self.directory.is_empty() {
            return Err(ParamError::invalid("logger.directory", "", "must name a directory"));
        }
        Ok(())
    }
}
