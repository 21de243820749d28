# Raster scan over a region of interest, in header.frame_id (normally specimen or odom).
Header header
string roi_id
float64 line_spacing   # m, from the array's acoustic-field coverage
float64 step           # m, between scan points along a line
ScanPoint[] points
