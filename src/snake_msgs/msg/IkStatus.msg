# Typed outcome of an inverse-kinematics solve.
uint8 SUCCESS = 0
uint8 MAX_ITERATIONS = 1   # tolerances not met within the iteration limit
uint8 TIMEOUT = 2          # time budget exhausted
uint8 NO_PROGRESS = 3      # stalled (singular or at joint limits)
uint8 UNREACHABLE = 4      # target outside the workspace or refused by the spine (joint limits)
uint8 INVALID_INPUT = 5    # NaN, wrong seed size, unknown solver or frame
uint8 value
string message
