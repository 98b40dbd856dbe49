# Measured (or simulated) valve spool position.

std_msgs/Header header
uint64 seq            # - : per-publisher sequence number, starts at 0 (used to count lost messages)

float64 spool         # - : normalised spool position, -1..1, positive = P to A = hoisting
