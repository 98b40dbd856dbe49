//! `mru.*`: where the suite's heave comes from and how often it is published.

use crate::params::{check, ParamError};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MruSource {
    /// The simulated heave of `heave.*` (sine, JONSWAP or none).
    Simulated,
    /// `ahc_msgs/msg/HeaveState` from another node, republished as the suite's heave.
    Topic,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MruParams {
    pub source: MruSource,
    /// Publication rate, Hz (a real MRU outputs 10 to 100 Hz).
    pub rate: f64,
    /// Input topic for the `topic` source (relative names resolve in the node's namespace).
    pub input_topic: String,
}

impl Default for MruParams {
    fn default() -> Self {
        MruParams { source: MruSource::Simulated, rate: 100.0, input_topic: "mru/input".into() }
    }
}

impl MruParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        check("mru.rate", self.rate, self.rate > 0.0 && self.rate <= 1000.0, "must be in (0, 1000] Hz")?;
        if self.input_topic.is_empty() {
            return Err(ParamError::invalid("mru.input_topic", "", "must name a topic"));
        }
        Ok(())
    }
}
