//! The node's status as `diagnostic_msgs/msg/DiagnosticArray` on
//! `/diagnostics`, the ROS convention for health counters (read by
//! `diagnostic_aggregator`, rqt's runtime monitor, or a plain echo): one
//! `DiagnosticStatus` with the input's counters as key/value strings.
//! Mirrored in `.msg` field order (CDR is positional): DiagnosticArray
//! {Header header, DiagnosticStatus[] status}; DiagnosticStatus {byte level,
//! string name, message, hardware_id, KeyValue[] values}; KeyValue {string
//! key, value}.

use ahc_core::heave::mru::Counters;
use ahc_msgs::Header;
use serde::{Deserialize, Serialize};

pub const TYPE_NAME: &str = "diagnostic_msgs/msg/DiagnosticArray";
pub const TOPIC: &str = "/diagnostics";

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct KeyValue {
    pub key: String,
    pub value: String,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    pub level: u8,
    pub name: String,
    pub message: String,
    pub hardware_id: String,
    pub values: Vec<KeyValue>,
}

impl DiagnosticStatus {
    pub const OK: u8 = 0;
    pub const WARN: u8 = 1;
    pub const ERROR: u8 = 2;
    pub const STALE: u8 = 3;

    /// The value of `key`, if present.
    pub fn value(&self, key: &str) -> Option<&str> {
        self.values.iter().find(|kv| kv.key == key).map(|kv| kv.value.as_str())
    }
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticArray {
    pub header: Header,
    pub status: Vec<DiagnosticStatus>,
}

/// What the status reports beside the counters.
pub struct Report<'a> {
    /// `<node fqn>: heave input`.
    pub name: &'a str,
    /// The source, e.g. `udp 127.0.0.1:5602 tss1`.
    pub hardware_id: &'a str,
    pub counters: &'a Counters,
    /// Whether the last heave published was valid, and how old it is (s).
    pub valid: bool,
    pub silent: bool,
    /// Errors since the previous report.
    pub new_errors: u64,
    /// Extra fixed facts (estimator, its lag, prediction horizon).
    pub facts: &'a [(String, String)],
}

pub fn status(r: &Report) -> DiagnosticStatus {
    let c = r.counters;
    let (level, message) = if r.silent {
        (DiagnosticStatus::STALE, "no input: heave invalid".to_string())
    } else if !r.valid {
        (DiagnosticStatus::ERROR, "heave invalid".to_string())
    } else if r.new_errors > 0 {
        (DiagnosticStatus::WARN, format!("{} bad frames since the last report", r.new_errors))
    } else {
        (DiagnosticStatus::OK, "heave valid".to_string())
    };
    let counts = [
        ("samples", c.samples),
        ("valid", c.valid),
        ("malformed", c.malformed),
        ("checksum", c.checksum),
        ("truncated", c.truncated),
        ("out_of_range", c.out_of_range),
        ("flagged_invalid", c.flagged_invalid),
        ("reduced", c.reduced),
        ("ignored", c.ignored),
        ("silent_events", c.silent_events),
        ("settling", c.settling),
    ];
    let mut values: Vec<KeyValue> =
        counts.iter().map(|(k, v)| KeyValue { key: (*k).into(), value: v.to_string() }).collect();
    values.push(KeyValue { key: "last_error".into(), value: c.last_error.clone() });
    values.extend(r.facts.iter().map(|(k, v)| KeyValue { key: k.clone(), value: v.clone() }));
    DiagnosticStatus { level, name: r.name.into(), message, hardware_id: r.hardware_id.into(), values }
}
