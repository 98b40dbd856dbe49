# Winch motor encoder, and the hook position derived from it.

std_msgs/Header header
uint64 seq            # - : per-publisher sequence number, starts at 0 (used to count lost messages)

int64 counts          # - : quadrature edge count since start
float64 motor_angle   # rad : motor shaft angle, positive hoisting
float64 motor_speed   # rad/s : motor shaft speed, positive hoisting
float64 hook_position # m : hook position relative to start, positive up (hoisted)
