# Pressures of the hydraulic rig's transducers, gauge (relative to atmosphere).

std_msgs/Header header
uint64 seq            # - : per-publisher sequence number, starts at 0 (used to count lost messages)

float64 p_supply      # Pa (gauge) : PT1, supply line
float64 p_tank        # Pa (gauge) : PT2, tank (return) line
float64 p_b           # Pa (gauge) : PT3, motor port B
float64 p_a           # Pa (gauge) : PT4, motor port A
