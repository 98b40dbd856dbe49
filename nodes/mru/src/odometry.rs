//! `nav_msgs/msg/Odometry` from the vessel's own navigation system, mirrored
//! field by field in `.msg` order (CDR is positional): header,
//! child_frame_id, pose (PoseWithCovariance: Pose {Point position,
//! Quaternion orientation}, float64[36] covariance), twist
//! (TwistWithCovariance: Twist {Vector3 linear, angular}, float64[36]).
//! A fixed-size array is written without a length, as a tuple; serde's
//! array impls stop at 32, so [`Covariance`] serialises itself.
//!
//! As heave: pose z (REP 103: z up). Roll and pitch from the orientation
//! (REP 103 body axes x forward, y left, z up: roll about x is port up,
//! as here; pitch about y is bow *down*, so it changes sign). The twist is
//! in the child (body) frame; its vertical part in the world is R v.

use ahc_core::heave::mru::{FrameError, MruSample, Quality};
use ahc_msgs::Header;
use serde::de::{Error as _, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

pub const TYPE_NAME: &str = "nav_msgs/msg/Odometry";

/// `float64[36]`: a 6x6 row-major covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Covariance(pub [f64; 36]);

impl Default for Covariance {
    fn default() -> Self {
        Covariance([0.0; 36])
    }
}

impl Serialize for Covariance {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(36)?;
        for v in &self.0 {
            t.serialize_element(v)?;
        }
        t.end()
    }
}

impl<'de> Deserialize<'de> for Covariance {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Covariance;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("36 float64")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Covariance, A::Error> {
                let mut c = [0.0; 36];
                for (i, v) in c.iter_mut().enumerate() {
                    *v = seq.next_element()?.ok_or_else(|| A::Error::invalid_length(i, &self))?;
                }
                Ok(Covariance(c))
            }
        }
        d.deserialize_tuple(36, V)
    }
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// geometry_msgs/Point: the same layout as Vector3.
    pub position: Vector3,
    pub orientation: Quaternion,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    pub pose: Pose,
    pub covariance: Covariance,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    pub linear: Vector3,
    pub angular: Vector3,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    pub twist: Twist,
    pub covariance: Covariance,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    pub header: Header,
    pub child_frame_id: String,
    pub pose: PoseWithCovariance,
    pub twist: TwistWithCovariance,
}

impl Quaternion {
    /// The unit quaternion of roll (about x) and pitch (about y, REP 103 signs).
    pub fn from_roll_pitch(roll: f64, pitch_ros: f64) -> Self {
        let (sr, cr) = (roll / 2.0).sin_cos();
        let (sp, cp) = (pitch_ros / 2.0).sin_cos();
        Quaternion { x: sr * cp, y: cr * sp, z: -sr * sp, w: cr * cp }
    }
}

/// A message for heave (up), roll (port up) and pitch (bow up), as the
/// vessel's system would publish it; `heave_rate` goes in the twist.
pub fn from_motion(header: Header, heave: f64, roll: f64, pitch: f64, heave_rate: f64) -> Odometry {
    let q = Quaternion::from_roll_pitch(roll, -pitch);
    let mut m = Odometry { header, child_frame_id: "base_link".into(), ..Odometry::default() };
    m.pose.pose.position.z = heave;
    m.pose.pose.orientation = q;
    // Body-frame velocity whose world vertical part is heave_rate: R^T (0, 0, v).
    let r = rotation(&q);
    m.twist.twist.linear = Vector3 { x: r[2][0] * heave_rate, y: r[2][1] * heave_rate, z: r[2][2] * heave_rate };
    m
}

fn rotation(q: &Quaternion) -> [[f64; 3]; 3] {
    let (x, y, z, w) = (q.x, q.y, q.z, q.w);
    [
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w)],
        [2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w)],
        [2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y)],
    ]
}

/// The MRU sample in an odometry message; `use_twist`: take the vertical
/// velocity from the twist (many publishers leave it zero when unknown).
pub fn to_sample(m: &Odometry, use_twist: bool) -> Result<MruSample, FrameError> {
    let p = &m.pose.pose;
    let q = &p.orientation;
    let values =
        [p.position.z, q.x, q.y, q.z, q.w, m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z];
    if values.iter().any(|v| !v.is_finite()) {
        return Err(FrameError::malformed("odometry with a non-finite pose or twist"));
    }
    let norm = (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt();
    let (roll, pitch, attitude_quality) = if (norm - 1.0).abs() < 1e-3 {
        let (x, y, z, w) = (q.x / norm, q.y / norm, q.z / norm, q.w / norm);
        let roll = (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y));
        let pitch_ros = (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin();
        (roll, -pitch_ros, Quality::Normal)
    } else {
        // An unset (all-zero) or broken orientation: heave still usable without a lever arm.
        (0.0, 0.0, Quality::Invalid)
    };
    let heave_rate = (use_twist && attitude_quality == Quality::Normal).then(|| {
        let r = rotation(q);
        let v = &m.twist.twist.linear;
        r[2][0] * v.x + r[2][1] * v.y + r[2][2] * v.z
    });
    Ok(MruSample { heave: p.position.z, roll, pitch, heave_rate, attitude_quality, ..MruSample::default() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn motion_round_trips_through_a_message() {
        let m = from_motion(Header::default(), 0.7, 0.05, -0.08, 0.3);
        let s = to_sample(&m, true).unwrap();
        assert!((s.heave - 0.7).abs() < 1e-12 && (s.roll - 0.05).abs() < 1e-12 && (s.pitch + 0.08).abs() < 1e-12);
        assert!((s.heave_rate.unwrap() - 0.3).abs() < 1e-12);
        assert_eq!(to_sample(&m, false).unwrap().heave_rate, None);
        let unset = Odometry::default();
        assert_eq!(to_sample(&unset, true).unwrap().attitude_quality, Quality::Invalid);
        let mut bad = m.clone();
        bad.pose.pose.position.z = f64::NAN;
        assert!(to_sample(&bad, false).is_err());
    }

    #[test]
    fn bow_up_is_negative_ros_pitch() {
        // A pitch of +0.1 rad about REP 103's y (left) axis lowers the bow.
        let q = Quaternion::from_roll_pitch(0.0, 0.1);
        let r = rotation(&q);
        assert!(r[2][0] < 0.0, "the body x axis points down after positive ROS pitch");
        let m = Odometry {
            pose: PoseWithCovariance { pose: Pose { orientation: q, ..Pose::default() }, ..Default::default() },
            ..Default::default()
        };
        assert!((to_sample(&m, false).unwrap().pitch + 0.1).abs() < 1e-12);
    }
}
