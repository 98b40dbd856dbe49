# Vessel heave motion as measured (MRU) or synthesised (sine, sea spectrum, replay).
# SI units; z up. Published by the MRU node, consumed by the regulator and the plant.

std_msgs/Header header
uint64 seq            # - : per-publisher sequence number, starts at 0 (used to count lost messages)

float64 heave         # m : heave displacement, positive up
float64 heave_rate    # m/s : heave velocity, positive up
float64 heave_accel   # m/s^2 : heave acceleration, positive up
float64 roll          # rad : roll angle, port side up positive
float64 pitch         # rad : pitch angle, bow up positive
bool valid            # - : true when the sample may be used for compensation

# Values of `source`: where the sample came from.
uint8 SOURCE_NONE=0
uint8 SOURCE_SINE=1
uint8 SOURCE_JONSWAP=2
uint8 SOURCE_TSS1=3
uint8 SOURCE_PSXN=4
uint8 SOURCE_KMB=5
uint8 SOURCE_FILE_REPLAY=6
uint8 SOURCE_TOPIC=7
uint8 source          # - : one of SOURCE_*
