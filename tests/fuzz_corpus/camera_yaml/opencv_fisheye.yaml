%YAML:1.0
---
model: OPENCV_FISHEYE
width: 640
height: 480
params: [400, 401, 320, 240, 0.1, -0.02, 0.003, -0.0004]
