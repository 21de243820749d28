# Backbone curve of the snake arm: a clamped B-spline in header.frame_id (normally snake_link_0 or odom).
Header header
uint8 degree                          # 3 for the cubic spines the controller uses
geometry_msgs/Point[] control_points  # m
float64[] knots                       # non-decreasing, size = control_points + degree + 1
uint32 committed                      # control points [0, committed) are permanent; the rest is the virtual path
