# Regulator output: normalised valve demand and its parts (demand = ffw + fb before limiting).

std_msgs/Header header
uint64 seq            # - : per-publisher sequence number, starts at 0 (used to count lost messages)

float64 demand        # - : normalised valve demand, -1..1, positive = P to A = hoisting
float64 ffw           # - : feedforward part of the demand
float64 fb            # - : feedback part of the demand
