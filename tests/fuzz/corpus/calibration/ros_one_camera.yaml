image_width: 640
image_height: 480
camera_name: narrow_stereo/left
camera_matrix:
   rows: 3
   cols: 3
   data: [ 640, 0, 319.5, 0, 640, 239.5, 0, 0, 1 ]
distortion_model: rational_polynomial
distortion_coefficients:
   rows: 1
   cols: 8
   data: [ -0.1, 0.01, 0, 0, 0, 0.002, 0, 0 ]
rectification_matrix:
   rows: 3
   cols: 3
   data: [ 1, 0, 0, 0, 1, 0, 0, 0, 1 ]
projection_matrix:
   rows: 3
   cols: 4
   data: [ 600, 0, 310, 0, 0, 600, 240, 0, 0, 0, 1, 0 ]
