//! A DDS subscription that keeps each sample's serialized bytes: the logger
//! records what was published, byte for byte, for any message type (the
//! extra topics need no Rust struct), and decodes only what it plots.
//!
//! ros2-client's subscriptions always deserialize; RustDDS (which it is built
//! on, re-exported as `ros2_client::dds::rustdds`) takes a deserializer
//! adapter per reader, so this reader's adapter copies the payload and puts
//! back the 4-byte encapsulation header DDS split off (`00 01 00 00` for
//! little-endian CDR), the form rosbag2 stores.
//!
//! The reader is created on the node's DDS participant with the node's topic,
//! so it matches publishers exactly as the node's own subscriptions do; it is
//! not listed in the node's `ros_discovery_info` (ros2-client keeps that
//! registration private), so `ros2 node info` does not show it.

use ahc_ros::ros2_client::dds::rustdds::{
    self,
    no_key::{Decode, DefaultDecoder, DeserializerAdapter, SimpleDataReader},
    QosPolicies, RepresentationIdentifier,
};
use ahc_ros::ros2_client::Name;
use ahc_ros::{Node, QosProfile};
use std::convert::Infallible;

/// One sample's bytes, encapsulation header first.
#[derive(Debug, Clone, PartialEq)]
pub struct RawSample {
    pub bytes: Vec<u8>,
}

/// The adapter: no deserialization, a copy.
pub struct RawAdapter;

#[derive(Clone, Copy)]
pub struct RawDecoder;

/// The encodings ROS 2 uses for topics (XCDR1, either byte order).
const ENCODINGS: [RepresentationIdentifier; 2] = [RepresentationIdentifier::CDR_LE, RepresentationIdentifier::CDR_BE];

impl DeserializerAdapter<RawSample> for RawAdapter {
    type Error = Infallible;
    type Decoded = RawSample;

    fn supported_encodings() -> &'static [RepresentationIdentifier] {
        &ENCODINGS
    }

    fn transform_decoded(decoded: RawSample) -> RawSample {
        decoded
    }
}

impl<'de> Decode<'de, RawSample> for RawDecoder {
    type Error = Infallible;

    fn decode_bytes(self, input: &'de [u8], encoding: RepresentationIdentifier) -> Result<RawSample, Infallible> {
        Ok(RawSample { bytes: with_encapsulation(input, encoding) })
    }
}

impl DefaultDecoder<RawSample> for RawAdapter {
    type Decoder = RawDecoder;
    const DECODER: RawDecoder = RawDecoder;
}

/// The payload with its encapsulation header (identifier, options 0).
pub fn with_encapsulation(payload: &[u8], encoding: RepresentationIdentifier) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(payload.len() + 4);
    bytes.extend_from_slice(&encoding.to_bytes());
    bytes.extend_from_slice(&[0, 0]);
    bytes.extend_from_slice(payload);
    bytes
}

pub type RawReader = SimpleDataReader<RawSample, RawAdapter>;

/// A raw reader of `type_name` on `topic` (resolved and remapped as the
/// node's names are), full name returned with it.
pub fn subscribe(node: &Node, topic: &str, type_name: &str, qos: &QosProfile) -> Result<(RawReader, String), String> {
    let full = node.names().resolve_topic(topic).map_err(|e| format!("{topic}: {e}"))?;
    let ty = ahc_ros::msg::message_type_name(type_name)?;
    let name = Name::parse(&full).map_err(|e| format!("{full}: {e}"))?;
    let dds_topic = node.ros2_node().create_topic(&name, ty, qos).map_err(|e| format!("topic {full}: {e}"))?;
    let policies = QosPolicies::from(qos);
    let subscriber: rustdds::Subscriber = node
        .ros2_context()
        .domain_participant()
        .create_subscriber(&policies)
        .map_err(|e| format!("DDS subscriber for {full}: {e}"))?;
    let reader = subscriber
        .create_simple_datareader_no_key::<RawSample, RawAdapter>(&dds_topic, Some(policies))
        .map_err(|e| format!("DDS reader for {full}: {e}"))?;
    Ok((reader, full))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_encapsulation_header_is_put_back() {
        assert_eq!(with_encapsulation(&[9, 8], RepresentationIdentifier::CDR_LE), [0, 1, 0, 0, 9, 8]);
        assert_eq!(with_encapsulation(&[], RepresentationIdentifier::CDR_BE), [0, 0, 0, 0]);
    }
}
