//! ahc_msgs
