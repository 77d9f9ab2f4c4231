%YAML:1.0
---
model: SIMPLE_RADIAL
width: 640
height: 480
params: [500, 320, 240, 0.01]
