# One probe pose of a scan plan: probe z along the inward surface normal, x along the element row.
geometry_msgs/Pose pose
uint32 line          # raster line index
uint32 index         # index along the line
float64 curvature    # 1/m, largest principal curvature of the surface there
