# One acoustic modem transmission (Tritech Micron style: half-duplex, 4-byte blocks).
# Published by a modem driver on reception (modem/rx) and sent to it for transmission (modem/tx).

uint8 KIND_RANGE_REQUEST = 0    # master asks a slave for a ranging reply (payload: requester data)
uint8 KIND_RANGE_REPLY = 1      # slave answers a ranging request (payload: piggybacked fields)
uint8 KIND_DATA = 2             # plain data block

std_msgs/Header header          # stamp: time the frame was handed to (tx) or received from (rx) the modem
string source_id                # transmitting vehicle, e.g. "auv"
string destination_id           # addressed vehicle, e.g. "leader_a" ("" = broadcast)
uint8 kind                      # one of KIND_*
uint8[] payload                 # raw payload bytes (<= 4 per acoustic block on the Micron)
builtin_interfaces/Time send_stamp     # time the first bit left the transmitter
builtin_interfaces/Time receive_stamp  # time the last bit reached the receiver (zero on tx)
