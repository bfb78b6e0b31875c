%YAML:1.0
---
image_width: 640
image_height: 480
K: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 6.5012373548900121e+02, 0., 3.2148147358675493e+02, 0.,
       6.5012745876291001e+02, 2.3810408506748072e+02, 0., 0., 1. ]
dist: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -6.0369042344062776e-02, 4.0404509555797011e-02,
       7.8658064770336365e-04, -5.0318345688606352e-04, 0. ]
split_direct: [ 0, 0, 320, 480 ]
split_mirror: [ 320, 0, 320, 480 ]
split_flip_mirror: 1
mirror_normal: [ 7.0694053628197417e-01, 1.2486286525773487e-04,
    7.0727297599344174e-01 ]
mirror_distance_mm: 4.5005990588567903e+02
rms_direct_px: 1.2457569757986927e-02
rms_mirror_px: 2.9589908838717593e-02
rms_all_px: 1.9507832871997213e-02
frames_used: 104
date: "2026-12-24T04:28:30Z"
intrinsics_only: 0
