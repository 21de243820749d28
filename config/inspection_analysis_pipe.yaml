# Analysis of an inspection (snake_inspection: loadAnalysisFile, map `analysis:`): the TFM images placed in the
# specimen frame by their probe poses, compounded into a voxel volume, defects extracted from it, the report's
# figures. The mission copies the settings it used into the inspection folder (analysis.yaml) and
# inspection_offline reads them back from there. Units: m, dB. This file is pipe_girth_weld's (an 11 mm wall;
# inspection_analysis.yaml is plate_behind_wall's).
analysis:
  frame_id: specimen            # the specimen frame the poses (and the results) are in
  volume:
    voxel: 0.5e-3               # m, voxel edge (the TFM pixels are 0.1 mm; the raster step is about 1 mm)
    compounding: max            # max | mean: max keeps a reflector's peak (peak dB and -6 dB sizing as on one image)
    elevation_half_width: -1.0  # m along the probe y per pixel; < 0: half the median step between frames
    depth: [2.0e-3, 9.5e-3]     # m below the outer surface: the front-wall echo (0-2 mm) and the back wall (11 mm) stay out
    pipe_outer_radius: 0.084    # m, the pipe's (OD 168 mm): the volume is unrolled round the specimen frame's x axis
                                # (the capture's specimen frame of a pipe: origin on the fitted axis, x along it)
  # region: {x: [-0.05, 0.05], y: [-0.025, 0.025]}   # coverage counted over it (unrolled: y is the arc at the
                                                     # outer surface; default: the frames' footprint)
  detection:
    threshold_db: -20.0         # detection level re the reference (the volume maximum unless reference_amplitude)
    reference_amplitude: 0.0    # > 0: fixed 0 dB amplitude in TFM units
    snr_db: 12.0                # and at least this far above the noise floor
    noise_percentile: 50.0      # noise floor: this percentile of the scanned voxels
    min_voxels: 3               # smaller components are noise
    merge_distance: 1.0e-3      # m: defects whose -6 dB boxes come this close are one defect (seen on two lines)
  report:
    title: "Inspection report"
    dynamic_range_db: 30.0      # colour scale of the figures
    bscan_half_width: -1.0      # m across a line; < 0: the images' half width (the swath of the line)
