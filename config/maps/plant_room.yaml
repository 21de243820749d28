image: plant_room.pgm
resolution: 0.025
origin: [-2.775, -3.125, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
