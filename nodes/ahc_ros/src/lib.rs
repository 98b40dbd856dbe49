//! Shared ROS 2 glue for the ahc nodes.
