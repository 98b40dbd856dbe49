//! The ROS environment variables that select the DDS domain and discovery.
//!
//! ros2-client and RustDDS read none of them, so the node does:
//! - `ROS_DOMAIN_ID`: 0..=232 (empty or unset: 0).
//! - `ROS_AUTOMATIC_DISCOVERY_RANGE`: `SUBNET` (default, also `SYSTEM_DEFAULT`
//!   and empty) or `LOCALHOST`. `LOCALHOST` restricts RustDDS to the loopback
//!   interface: only `127.0.0.1` is advertised, no multicast group is joined
//!   or sent to, and SPDP announcements go to the well-known unicast ports of
//!   participants 0..11 on `127.0.0.1`. `OFF` is refused: it means "static
//!   peers only", and RustDDS has no static-peer list.
//! - `ROS_LOCALHOST_ONLY=1` (deprecated) means `LOCALHOST` when the range is unset.
//! - `ROS_STATIC_PEERS`: loopback peers are already covered by the above;
//!   other peers cannot be added (reported as a warning by the node).

/// Which interfaces discovery uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DiscoveryRange {
    /// Every interface (multicast on the LAN): the ROS default.
    Subnet,
    /// Loopback only.
    Localhost,
}

/// The DDS settings from the environment.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DdsEnv {
    pub domain_id: u16,
    pub range: DiscoveryRange,
    /// `ROS_STATIC_PEERS` entries (`;`-separated) that are not on this host's
    /// loopback; RustDDS cannot reach these.
    pub unsupported_static_peers: Vec<String>,
}

/// The largest domain id whose ports fit (ROS documents 0..=232 on Linux).
pub const MAX_DOMAIN_ID: u16 = 232;

/// An environment variable with a value the node cannot use.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("environment variable {var}={value:?}: {reason}")]
pub struct EnvError {
    pub var: &'static str,
    pub value: String,
    pub reason: String,
}

impl DdsEnv {
    /// Reads this process's environment.
    pub fn from_env() -> Result<DdsEnv, EnvError> {
        DdsEnv::from_lookup(|k| std::env::var(k).ok())
    }

    /// Reads variables through `get` (for tests).
    pub fn from_lookup(get: impl Fn(&str) -> Option<String>) -> Result<DdsEnv, EnvError> {
        let domain_id = match get("ROS_DOMAIN_ID").map(|v| v.trim().to_string()) {
            None => 0,
            Some(v) if v.is_empty() => 0,
            Some(v) => match v.parse::<u16>() {
                Ok(id) if id <= MAX_DOMAIN_ID => id,
                _ => {
                    return Err(EnvError {
                        var: "ROS_DOMAIN_ID",
                        value: v,
                        reason: format!("must be an integer 0..={MAX_DOMAIN_ID}"),
                    })
                }
            },
        };
        let range_var = get("ROS_AUTOMATIC_DISCOVERY_RANGE").map(|v| v.trim().to_string());
        let range = match range_var.as_deref() {
            None | Some("") => {
                if get("ROS_LOCALHOST_ONLY").as_deref().map(str::trim) == Some("1") {
                    DiscoveryRange::Localhost
                } else {
                    DiscoveryRange::Subnet
                }
            }
            Some(v) => match v.to_ascii_uppercase().as_str() {
                "SUBNET" | "SYSTEM_DEFAULT" => DiscoveryRange::Subnet,
                "LOCALHOST" => DiscoveryRange::Localhost,
                "OFF" => {
                    return Err(EnvError {
                        var: "ROS_AUTOMATIC_DISCOVERY_RANGE",
                        value: v.into(),
                        reason: "OFF (static peers only) is not supported: RustDDS has no \
                                 static-peer list; use LOCALHOST or SUBNET"
                            .into(),
                    })
                }
                _ => {
                    return Err(EnvError {
                        var: "ROS_AUTOMATIC_DISCOVERY_RANGE",
                        value: v.into(),
                        reason: "expected SUBNET, LOCALHOST or SYSTEM_DEFAULT".into(),
                    })
                }
            },
        };
        let unsupported_static_peers = get("ROS_STATIC_PEERS")
            .unwrap_or_default()
            .split(';')
            .map(str::trim)
            .filter(|p| !p.is_empty() && !is_loopback(p))
            .map(str::to_string)
            .collect();
        Ok(DdsEnv { domain_id, range, unsupported_static_peers })
    }
}

fn is_loopback(peer: &str) -> bool {
    peer == "localhost" || peer.parse::<std::net::IpAddr>().is_ok_and(|ip| ip.is_loopback())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn env(pairs: &[(&str, &str)]) -> Result<DdsEnv, EnvError> {
        let map: HashMap<String, String> = pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
        DdsEnv::from_lookup(|k| map.get(k).cloned())
    }

    #[test]
    fn defaults() {
        let e = env(&[]).unwrap();
        assert_eq!(e.domain_id, 0);
        assert_eq!(e.range, DiscoveryRange::Subnet);
        assert!(e.unsupported_static_peers.is_empty());
        assert_eq!(env(&[("ROS_DOMAIN_ID", "")]).unwrap().domain_id, 0);
    }

    #[test]
    fn domain_id_is_validated() {
        assert_eq!(env(&[("ROS_DOMAIN_ID", "142")]).unwrap().domain_id, 142);
        assert_eq!(env(&[("ROS_DOMAIN_ID", " 232 ")]).unwrap().domain_id, 232);
        for bad in ["233", "-1", "abc", "1.5", "70000"] {
            let e = env(&[("ROS_DOMAIN_ID", bad)]).unwrap_err();
            assert!(e.to_string().contains("ROS_DOMAIN_ID") && e.to_string().contains("0..=232"), "{e}");
        }
    }

    #[test]
    fn discovery_range() {
        let r = |v: &str| env(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", v)]).map(|e| e.range);
        assert_eq!(r("LOCALHOST").unwrap(), DiscoveryRange::Localhost);
        assert_eq!(r("localhost").unwrap(), DiscoveryRange::Localhost);
        assert_eq!(r("SUBNET").unwrap(), DiscoveryRange::Subnet);
        assert_eq!(r("SYSTEM_DEFAULT").unwrap(), DiscoveryRange::Subnet);
        assert!(r("OFF").unwrap_err().reason.contains("static"));
        assert!(r("LAN").is_err());
        let legacy = env(&[("ROS_LOCALHOST_ONLY", "1")]).unwrap();
        assert_eq!(legacy.range, DiscoveryRange::Localhost);
        let both = env(&[("ROS_LOCALHOST_ONLY", "1"), ("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")]).unwrap();
        assert_eq!(both.range, DiscoveryRange::Subnet);
    }

    #[test]
    fn static_peers_off_this_host_are_reported() {
        let e = env(&[("ROS_STATIC_PEERS", "127.0.0.1; localhost;192.168.1.7;;robot.local")]).unwrap();
        assert_eq!(e.unsupported_static_peers, ["192.168.1.7", "robot.local"]);
    }
}
