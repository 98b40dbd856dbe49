//! Message types: the project's (`ahc_msgs`), and the few standard ones the
//! glue and its tests need (`std_msgs/Float64`, `std_msgs/String`,
//! `rosgraph_msgs/Clock`), declared the way `ahc_msgs` declares its own
//! (field order = `.msg` order = CDR layout; nothing on the wire checks it).
//!
//! Any type implementing [`Message`] can be published and subscribed with
//! [`crate::Node::publisher`] / [`crate::Node::subscription`]; other serde
//! types go through the `_as` variants with an explicit type name.

use serde::{Deserialize, Serialize};

pub use ahc_msgs::{Header, Message, RosType, Time};

macro_rules! standard_message {
    ($(#[doc = $doc:literal])* $pkg:literal, $name:ident, $ros_name:literal { $($field:ident : $ty:ty),* }) => {
        $(#[doc = $doc])*
        #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
        pub struct $name {
            $(pub $field: $ty,)*
        }
        impl RosType for $name {
            const ROS_TYPE: &'static str = concat!($pkg, "/", $ros_name);
        }
        impl Message for $name {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $ros_name;
            const TYPE_NAME: &'static str = concat!($pkg, "/msg/", $ros_name);
            const DDS_TYPE_NAME: &'static str = concat!($pkg, "::msg::dds_::", $ros_name, "_");
            const FIELDS: &'static [(&'static str, &'static str)] =
                &[$((stringify!($field), <$ty as RosType>::ROS_TYPE),)*];
            const CONSTANTS: &'static [(&'static str, &'static str, &'static str)] = &[];
        }
    };
}

standard_message!(
    /// `std_msgs/msg/Float64`.
    "std_msgs", Float64, "Float64" { data: f64 }
);
standard_message!(
    /// `std_msgs/msg/Bool` (the suite's emergency stop).
    "std_msgs", Bool, "Bool" { data: bool }
);
standard_message!(
    /// `std_msgs/msg/String`.
    "std_msgs", StringMsg, "String" { data: String }
);
standard_message!(
    /// `rosgraph_msgs/msg/Clock`, the message on `/clock`.
    "rosgraph_msgs", ClockMsg, "Clock" { clock: Time }
);

/// Parses a ROS message type name, `pkg/msg/Type` (or the short `pkg/Type`),
/// into ros2-client's form, which puts it on the wire as `pkg::msg::dds_::Type_`.
pub fn message_type_name(ros_name: &str) -> Result<ros2_client::MessageTypeName, String> {
    let parts: Vec<&str> = ros_name.split('/').collect();
    let (pkg, ty) = match parts.as_slice() {
        [pkg, "msg", ty] | [pkg, ty] => (*pkg, *ty),
        _ => return Err(format!("message type `{ros_name}` is not `package/msg/Type`")),
    };
    let ident = |s: &str| {
        s.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
            && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
    };
    if !ident(pkg) || !ident(ty) {
        return Err(format!("message type `{ros_name}` is not `package/msg/Type`"));
    }
    Ok(ros2_client::MessageTypeName::new(pkg, ty))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_names_map_to_dds_names() {
        let t = message_type_name("rosgraph_msgs/msg/Clock").unwrap();
        assert_eq!(t.dds_msg_type(), "rosgraph_msgs::msg::dds_::Clock_");
        let t = message_type_name("std_msgs/Float64").unwrap();
        assert_eq!(t.dds_msg_type(), "std_msgs::msg::dds_::Float64_");
        for bad in ["Float64", "std_msgs/srv/X", "a/msg/b/c", "std msgs/msg/X", "/msg/X"] {
            assert!(message_type_name(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn standard_messages_describe_themselves_like_ahc_msgs() {
        assert_eq!(ClockMsg::TYPE_NAME, "rosgraph_msgs/msg/Clock");
        assert_eq!(ClockMsg::DDS_TYPE_NAME, "rosgraph_msgs::msg::dds_::Clock_");
        assert_eq!(ClockMsg::FIELDS, &[("clock", "builtin_interfaces/Time")]);
        assert_eq!(Float64::FIELDS, &[("data", "float64")]);
        assert_eq!(StringMsg::TYPE_NAME, "std_msgs/msg/String");
        for dds in [ClockMsg::DDS_TYPE_NAME, Float64::DDS_TYPE_NAME, Header::DDS_TYPE_NAME] {
            let ros = dds.replace("::msg::dds_::", "/msg/");
            let ros = ros.trim_end_matches('_');
            assert_eq!(message_type_name(ros).unwrap().dds_msg_type(), dds);
        }
    }
}
