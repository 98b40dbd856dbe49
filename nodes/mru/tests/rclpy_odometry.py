"""Publishes nav_msgs/msg/Odometry from rclpy (Fast DDS), for the check that
ahc-mru's Rust mirror of it reads the same CDR (tests/topics.rs).

Usage: python rclpy_odometry.py TOPIC SECONDS
Motion: heave 0.5 sin(2 pi 0.2 t) m, roll 0.05 rad, pitch (bow up) 0.03 rad,
body-frame vertical velocity 0.25 m/s (after the pose covariance), covariances filled with their index (so that a misplaced array shows).
"""
import math
import sys
import time

import rclpy
from nav_msgs.msg import Odometry


def quaternion(roll, pitch_ros):
    sr, cr = math.sin(roll / 2), math.cos(roll / 2)
    sp, cp = math.sin(pitch_ros / 2), math.cos(pitch_ros / 2)
    return sr * cp, cr * sp, -sr * sp, cr * cp


def main():
    topic, seconds = sys.argv[1], float(sys.argv[2])
    rclpy.init()
    node = rclpy.create_node("odometry_source")
    pub = node.create_publisher(Odometry, topic, 10)
    start = time.monotonic()
    while time.monotonic() - start < seconds:
        t = time.monotonic() - start
        m = Odometry()
        m.header.stamp = node.get_clock().now().to_msg()
        m.header.frame_id = "odom"
        m.child_frame_id = "base_link"
        m.pose.pose.position.x = 12.0
        m.pose.pose.position.z = 0.5 * math.sin(2 * math.pi * 0.2 * t)
        x, y, z, w = quaternion(0.05, -0.03)
        m.pose.pose.orientation.x, m.pose.pose.orientation.y = x, y
        m.pose.pose.orientation.z, m.pose.pose.orientation.w = z, w
        m.pose.covariance = [float(i) for i in range(36)]
        m.twist.twist.linear.z = 0.25
        m.twist.covariance = [float(100 + i) for i in range(36)]
        pub.publish(m)
        time.sleep(0.02)
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
