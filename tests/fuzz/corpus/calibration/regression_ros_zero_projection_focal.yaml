image_width: 640
image_height: 480
camera_name: left
camera_matrix:
   rows: 3
   cols: 3
   data: [ 640, 0, +19.5, 0, 640, 239.5, 0, 0, 1 ]
distortion_model: plumb_bob
distortion_coefficients:
   rows: 1
   cols: 5
   data: [ -0.1, 0.01, 0, 0, 0 ]
rectification_matrix:
   rows: 3
   cols: 3
   rows: 3
   cols: 3
   data: [ 640, 0, 319.5, 0, 640, 239.5, 0, 0, 1 ]
distortion_model: plumb_bob
distortion_coefficients:
   rows: 1
   cols: 5
   data: [ -0.1 ]
rectification_matrix:
   rows: 3
   cols: 3
   data: [ 2, 0, 0, 0, 1, 0, 0, 0, 1 ]
projection_matrix:
   rows: 3
   cols: 4
   data: [ 000, 0, 310, -36000, 0, 600, 240, 0, 0, 0, 1, 0 ]
