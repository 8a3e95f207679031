%YAML:1.0
---
image_width: 640
image_height: 480
M1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 640.0, 0.0, 319.5, 0.0, 640.0, 239.5, 0.0, 0.0, 1.0 ]
D1: !!opencv-matrix
   rows: 1
   cols: 8
   dt: d
   data: [ -0.1, 0.01, 0.0, 0.0, 0.0, 0.01, 0.0, 0.0 ]
M2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 642.0, 0.0, 321.0, 0.0, 642.0, 240.0, 0.0, 0.0, 1.0 ]
D2: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -0.05, 0.02, 0.0, 0.001, 0.001 ]
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0 ]
T: !!opencv-matrix
   rows: 1
   cols: 3
   dt: d
   data: [ -60.0, 0.0, 0.0 ]
R1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0 ]
R2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0 ]
P1: !!opencv-matrix
   rows: 3
   cols: 4
   dt: d
   data: [ 600.0, 0.0, 310.0, 0.0, 0.0, 600.0, 240.0, 0.0, 0.0, 0.0, 1.0, 0.0 ]
P2: !!opencv-matrix
   rows: 3
   cols: 4
   dt: d
   data: [ 600.0, 0.0, 310.0, -36000.0, 0.0, 600.0, 240.0, 0.0, 0.0, 0.0, 1.0, 0.0 ]
