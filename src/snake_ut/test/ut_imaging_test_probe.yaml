# 16 elements of the 5L64's pitch (ut_imaging rostests).
probe: {name: 5L16-test, elements: 16, pitch: 0.6e-3, element_width: 0.5e-3, elevation: 10.0e-3, centre_frequency: 5.0e6, bandwidth: 0.6}
