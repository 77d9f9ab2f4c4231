%YAML:1.0
---
model: OPENCV
width: 640
height: 480
params: [500, 501, 320, 240, 0.01, -0.002, 0.0001, 0.0002]
