Header header
MotorState[] motors
