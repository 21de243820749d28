# State of one RMD-L motor (or brake channel) as read over CAN.
uint8 id                 # CAN node id (request/reply on 0x140 + id)
string name              # e.g. cable_3_1, feed
float64 position         # rad, multi-turn output angle
float64 velocity         # rad/s
float64 current          # A, torque current iq
float64 temperature      # deg C
uint16 encoder           # raw 14-bit encoder count 0..16383
float64 voltage          # V, bus voltage from status 1
uint8 error_flags        # raw status-1 error byte
uint8 ERROR_UNDER_VOLTAGE = 1
uint8 ERROR_OVER_TEMPERATURE = 8
bool brake_engaged
bool responding          # false when the motor missed its last replies
float64 round_trip       # s, last request -> reply latency
